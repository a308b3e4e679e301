#include "indexer/index/content_hash.h"

#include <fstream>

#include <gtest/gtest.h>

#include "indexer/core/sample_error.h"
#include "indexer/io/diligent_format.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_catalogue.h"

namespace textile::index {
namespace {
namespace fs = std::filesystem;

// Published FNV-1a 64 test vectors (Noll's fnv test suite).
TEST(Fnv1a64, MatchesReferenceVectors) {
  EXPECT_EQ(Fnv1a64().hex(), "cbf29ce484222325");
  Fnv1a64 a;
  a.Update("a");
  EXPECT_EQ(a.hex(), "af63dc4c8601ec8c");
  Fnv1a64 foobar;
  foobar.Update("foo");
  foobar.Update("bar");  // incremental = one shot
  EXPECT_EQ(foobar.hex(), "85944171f73967e8");
}

TEST(SampleContentHash, ChangesWithAnyInputByteAndWithTheOptions) {
  const testing::TempDir temp("hash_sample");
  const fs::path dir = temp / "s";
  testing::WriteSample(dir, 16, 16, 1);
  const std::string h = SampleContentHash(dir, "s", "opts");
  EXPECT_EQ(h.rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(h, SampleContentHash(dir, "s", "opts"));
  EXPECT_NE(h, SampleContentHash(dir, "s", "other-opts"));
  {
    std::fstream f(dir / "img2.png", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x5a');
  }
  EXPECT_NE(h, SampleContentHash(dir, "s", "opts"));
}

TEST(SampleContentHash, IgnoresFilesTheReaderDoesNotRead) {
  const testing::TempDir temp("hash_side_files");
  const fs::path dir = temp / "s";
  testing::WriteSample(dir, 16, 16, 2);
  const std::string h = SampleContentHash(dir, "s", "");
  std::ofstream(dir / "normal_gt.npy") << "ground truth";
  std::ofstream(dir / "notes.txt") << "notes";
  EXPECT_EQ(h, SampleContentHash(dir, "s", ""));
  std::ofstream(dir / "light_intensities.txt") << "2 2 2\n1 1 1\n1 1 1\n1 1 1\n";
  EXPECT_NE(h, SampleContentHash(dir, "s", ""));  // an input the reader does read
  // filenames.txt, both light files, mask.png and the 4 images.
  EXPECT_EQ(io::SampleInputFiles(dir, "s").size(), 4u + 4u);
}

TEST(SampleContentHash, MissingPathIsASampleError) {
  EXPECT_THROW(SampleContentHash("/nonexistent/sample", "s", ""), SampleError);
}

}  // namespace
}  // namespace textile::index
