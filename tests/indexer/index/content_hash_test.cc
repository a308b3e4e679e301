#include "indexer/index/content_hash.h"

#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>
#include <xxhash.h>

#include "indexer/core/sample_error.h"
#include "indexer/io/diligent_format.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_catalogue.h"

namespace textile::index {
namespace {
namespace fs = std::filesystem;

std::string Hash(const fs::path& dir, std::string_view options) {
  return SampleContentHash(io::ReadSampleFiles(dir, "s"), options);
}

// The framing the hash pins (store schema 2): per file its name, its size as 8 little-endian
// bytes and its bytes, in the reader's order, then the options; one XXH3-64 over all of it.
TEST(SampleContentHash, IsXxh3OverNamesSizesBytesAndOptions) {
  io::SampleFiles files;
  files.files = {{"a.png", "12345"}, {"light_directions.txt", "0 0 1\n"}};
  std::string stream;
  for (const auto& f : files.files) {
    const uint64_t size = f.bytes.size();
    stream += f.name + std::string(reinterpret_cast<const char*>(&size), 8) + f.bytes;
  }
  stream += "opts";
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx",
                static_cast<unsigned long long>(XXH3_64bits(stream.data(), stream.size())));
  EXPECT_EQ(SampleContentHash(files, "opts"), std::string("xxh3:") + hex);
  // XXH3-64 of nothing, from xxHash's own test vectors (sanity of the library build).
  EXPECT_EQ(XXH3_64bits(nullptr, 0), 0x2D06800538D394C2ull);
}

TEST(SampleContentHash, ChangesWithAnyInputByteAndWithTheOptions) {
  const testing::TempDir temp("hash_sample");
  const fs::path dir = temp / "s";
  testing::WriteSample(dir, 16, 16, 1);
  const std::string h = Hash(dir, "opts");
  EXPECT_EQ(h.rfind("xxh3:", 0), 0u);
  EXPECT_EQ(h.size(), 5u + 16u);
  EXPECT_EQ(h, Hash(dir, "opts"));
  EXPECT_NE(h, Hash(dir, "other-opts"));
  {
    std::fstream f(dir / "img2.png", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x5a');
  }
  EXPECT_NE(h, Hash(dir, "opts"));
}

TEST(SampleContentHash, CoversExactlyTheFilesTheReaderReads) {
  const testing::TempDir temp("hash_side_files");
  const fs::path dir = temp / "s";
  testing::WriteSample(dir, 16, 16, 2);
  const std::string h = Hash(dir, "");
  std::ofstream(dir / "normal_gt.npy") << "ground truth";
  std::ofstream(dir / "notes.txt") << "notes";
  EXPECT_EQ(h, Hash(dir, ""));
  std::ofstream(dir / "light_intensities.txt") << "2 2 2\n1 1 1\n1 1 1\n1 1 1\n";
  EXPECT_NE(h, Hash(dir, ""));  // an input the reader does read
  // filenames.txt, both light files, mask.png and the 4 images, each read once, and the decoder
  // takes the sample from those bytes.
  const io::SampleFiles files = io::ReadSampleFiles(dir, "s");
  ASSERT_EQ(files.files.size(), 4u + 4u);
  uint64_t on_disk = 0;
  for (const auto& f : files.files) on_disk += fs::file_size(dir / f.name);
  EXPECT_EQ(files.bytes(), on_disk);
  const PhotometricSample sample = io::DecodePhotometricSample(files, "s");
  EXPECT_EQ(sample.num_lights(), 4);
  EXPECT_EQ(cv::norm(sample.images[3], io::ReadPhotometricSample(dir, "s").images[3],
                     cv::NORM_INF),
            0.0);
}

TEST(SampleContentHash, MissingPathIsASampleError) {
  EXPECT_THROW(io::ReadSampleFiles("/nonexistent/sample", "s"), SampleError);
}

}  // namespace
}  // namespace textile::index
