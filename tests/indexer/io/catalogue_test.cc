#include "indexer/io/catalogue.h"

#include <fstream>

#include <gtest/gtest.h>

#include "tests/testing/temp_dir.h"

namespace textile {
namespace {
namespace fs = std::filesystem;

// Each test writes its manifest (and an "a" folder beside it) into a directory of its own.
class Catalogue : public ::testing::Test {
 protected:
  fs::path WriteManifest(const std::string& text) {
    fs::create_directories(temp_ / "a");
    std::ofstream(temp_ / "manifest.jsonl") << text;
    return temp_ / "manifest.jsonl";
  }
  const testing::TempDir temp_{"catalogue"};
};

TEST_F(Catalogue, ResolvesRelativePathsAgainstTheManifestDirectory) {
  const fs::path manifest = WriteManifest(R"({"id": "x", "path": "a/x", "class": "wool"}

{"id": "y", "path": "./a/../a/y"}
)");
  const io::Catalogue c = io::ReadCatalogue(manifest);
  ASSERT_EQ(c.entries.size(), 2u);
  EXPECT_TRUE(c.issues.empty());
  EXPECT_EQ(c.entries[0].path, manifest.parent_path() / "a" / "x");
  EXPECT_EQ(c.entries[0].class_name, "wool");
  EXPECT_EQ(c.entries[1].path, manifest.parent_path() / "a" / "y");
  EXPECT_EQ(c.entries[1].line, 3);
}

TEST_F(Catalogue, PathEscapingTheRootIsAnErrorOfThatSampleUnlessAllowed) {
  const fs::path manifest = WriteManifest(R"({"id": "bad", "path": "../../etc"}
{"id": "abs", "path": "/etc"}
{"id": "ok", "path": "a"}
)");
  const io::Catalogue c = io::ReadCatalogue(manifest);
  ASSERT_EQ(c.entries.size(), 1u);
  ASSERT_EQ(c.issues.size(), 2u);
  EXPECT_EQ(c.issues[0].sample, "bad");
  EXPECT_TRUE(c.issues[0].sample_error);
  EXPECT_NE(c.issues[0].cause.find("escapes the catalogue root"), std::string::npos);
  EXPECT_EQ(io::ReadCatalogue(manifest, {{}, /*allow_outside_root=*/true}).entries.size(), 3u);
}

TEST_F(Catalogue, SymlinkOutOfTheRootCountsAsOutside) {
  const fs::path manifest = WriteManifest(R"({"id": "l", "path": "link"})" "\n");
  fs::create_directory_symlink("/tmp", manifest.parent_path() / "link");
  EXPECT_EQ(io::ReadCatalogue(manifest).entries.size(), 0u);
}

TEST_F(Catalogue, DuplicateIdIsAnErrorForTheSecondOnly) {
  const fs::path manifest = WriteManifest(R"({"id": "x", "path": "a/1"}
{"id": "x", "path": "a/2"}
)");
  const io::Catalogue c = io::ReadCatalogue(manifest);
  ASSERT_EQ(c.entries.size(), 1u);
  EXPECT_EQ(c.entries[0].path.filename(), "1");
  ASSERT_EQ(c.issues.size(), 1u);
  EXPECT_EQ(c.issues[0].line, 2);
  EXPECT_NE(c.issues[0].cause.find("duplicate id"), std::string::npos);
}

TEST_F(Catalogue, MalformedLinesAreRecordedAndSkipped) {
  const fs::path manifest = WriteManifest(R"({"id": "x", "path": "a"
[1, 2]
{"path": "a"}
{"id": 3, "path": "a"}
{"id": "y"}
{"id": "z", "path": "a", "class": 5}
{"id": "ok", "path": "a"}
)");
  const io::Catalogue c = io::ReadCatalogue(manifest);
  ASSERT_EQ(c.entries.size(), 1u);
  EXPECT_EQ(c.entries[0].id, "ok");
  ASSERT_EQ(c.issues.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(c.issues[i].line, i + 1);
  EXPECT_NE(c.issues[0].cause.find("malformed JSON"), std::string::npos);
}

// A number beyond a double is nlohmann::json's out_of_range, not a parse_error: still the
// line's issue, and the lines after it are read.
TEST_F(Catalogue, ANumberBeyondADoubleIsThatLinesIssue) {
  const fs::path manifest =
      WriteManifest(R"({"id": "n", "path": "a", "x": 9999999999e99999997777775555}
{"id": "ok", "path": "a"}
)");
  const io::Catalogue c = io::ReadCatalogue(manifest);
  ASSERT_EQ(c.entries.size(), 1u);
  EXPECT_EQ(c.entries[0].id, "ok");
  ASSERT_EQ(c.issues.size(), 1u);
  EXPECT_EQ(c.issues[0].line, 1);
  EXPECT_NE(c.issues[0].cause.find("malformed JSON"), std::string::npos) << c.issues[0].cause;
}

TEST_F(Catalogue, UnreadableManifestThrows) {
  EXPECT_THROW(io::ReadCatalogue("/nonexistent/manifest.jsonl"), std::runtime_error);
}

}  // namespace
}  // namespace textile
