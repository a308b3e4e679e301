#include "indexer/io/catalogue.h"

#include <fstream>

#include <gtest/gtest.h>

namespace textile {
namespace {
namespace fs = std::filesystem;

fs::path WriteManifest(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("textile_catalogue_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir / "a");
  std::ofstream(dir / "manifest.jsonl") << text;
  return dir / "manifest.jsonl";
}

TEST(Catalogue, ResolvesRelativePathsAgainstTheManifestDirectory) {
  const fs::path manifest = WriteManifest(
      "relative", "{\"id\": \"x\", \"path\": \"a/x\", \"class\": \"wool\"}\n\n{\"id\": \"y\", \"path\": \"./a/../a/y\"}\n");
  const io::Catalogue c = io::ReadCatalogue(manifest);
  ASSERT_EQ(c.entries.size(), 2u);
  EXPECT_TRUE(c.issues.empty());
  EXPECT_EQ(c.entries[0].path, manifest.parent_path() / "a" / "x");
  EXPECT_EQ(c.entries[0].class_name, "wool");
  EXPECT_EQ(c.entries[1].path, manifest.parent_path() / "a" / "y");
  EXPECT_EQ(c.entries[1].line, 3);
}

TEST(Catalogue, PathEscapingTheRootIsAnErrorOfThatSampleUnlessAllowed) {
  const fs::path manifest = WriteManifest(
      "escape", "{\"id\": \"bad\", \"path\": \"../../etc\"}\n{\"id\": \"abs\", \"path\": \"/etc\"}\n"
                "{\"id\": \"ok\", \"path\": \"a\"}\n");
  const io::Catalogue c = io::ReadCatalogue(manifest);
  ASSERT_EQ(c.entries.size(), 1u);
  ASSERT_EQ(c.issues.size(), 2u);
  EXPECT_EQ(c.issues[0].sample, "bad");
  EXPECT_TRUE(c.issues[0].sample_error);
  EXPECT_NE(c.issues[0].cause.find("escapes the catalogue root"), std::string::npos);
  EXPECT_EQ(io::ReadCatalogue(manifest, {{}, /*allow_outside_root=*/true}).entries.size(), 3u);
}

TEST(Catalogue, SymlinkOutOfTheRootCountsAsOutside) {
  const fs::path manifest = WriteManifest("symlink", "{\"id\": \"l\", \"path\": \"link\"}\n");
  fs::create_directory_symlink("/tmp", manifest.parent_path() / "link");
  EXPECT_EQ(io::ReadCatalogue(manifest).entries.size(), 0u);
}

TEST(Catalogue, DuplicateIdIsAnErrorForTheSecondOnly) {
  const fs::path manifest = WriteManifest(
      "dup", "{\"id\": \"x\", \"path\": \"a/1\"}\n{\"id\": \"x\", \"path\": \"a/2\"}\n");
  const io::Catalogue c = io::ReadCatalogue(manifest);
  ASSERT_EQ(c.entries.size(), 1u);
  EXPECT_EQ(c.entries[0].path.filename(), "1");
  ASSERT_EQ(c.issues.size(), 1u);
  EXPECT_EQ(c.issues[0].line, 2);
  EXPECT_NE(c.issues[0].cause.find("duplicate id"), std::string::npos);
}

TEST(Catalogue, MalformedLinesAreRecordedAndSkipped) {
  const fs::path manifest = WriteManifest(
      "malformed", "{\"id\": \"x\", \"path\": \"a\"\n[1, 2]\n{\"path\": \"a\"}\n{\"id\": 3, \"path\": \"a\"}\n"
                   "{\"id\": \"y\"}\n{\"id\": \"z\", \"path\": \"a\", \"class\": 5}\n{\"id\": \"ok\", \"path\": \"a\"}\n");
  const io::Catalogue c = io::ReadCatalogue(manifest);
  ASSERT_EQ(c.entries.size(), 1u);
  EXPECT_EQ(c.entries[0].id, "ok");
  ASSERT_EQ(c.issues.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(c.issues[i].line, i + 1);
  EXPECT_NE(c.issues[0].cause.find("malformed JSON"), std::string::npos);
}

TEST(Catalogue, UnreadableManifestThrows) {
  EXPECT_THROW(io::ReadCatalogue("/nonexistent/manifest.jsonl"), std::runtime_error);
}

}  // namespace
}  // namespace textile
