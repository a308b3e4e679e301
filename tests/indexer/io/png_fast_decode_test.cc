#include "indexer/io/png_fast_decode.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <libdeflate.h>
#include <opencv2/imgcodecs.hpp>
#include <png.h>

#include "indexer/core/sample_error.h"
#include "indexer/io/diligent_format.h"
#include "tests/testing/read_file.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_catalogue.h"

namespace textile {
namespace {
namespace fs = std::filesystem;

// What a decode gave: the pixels, or the error's text.
struct Outcome {
  cv::Mat image;
  std::string error;
};

Outcome DecodeWith(cv::Mat (*decode)(std::string_view, const std::string&, const std::string&),
            const std::string& bytes) {
  try {
    return {decode(bytes, "img.png", "t"), ""};
  } catch (const std::exception& e) {  // SampleError, or whatever else escaped before
    return {cv::Mat(), e.what()};
  }
}

bool SameBits(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

// DecodeLinearImage (fast path, OpenCV behind it) against DecodeLinearImageOpenCv (the decode
// before the fast path): the same error text, or the same pixels bit for bit. Returns whether
// the fast path answered.
bool ExpectSameAsOpenCv(const std::string& bytes, const std::string& what) {
  const Outcome ref = DecodeWith(io::DecodeLinearImageOpenCv, bytes);
  const std::optional<cv::Mat> fast = io::DecodePngLinearRgb(bytes);
  if (fast) {
    EXPECT_TRUE(ref.error.empty()) << what << ": the fast path decoded what OpenCV refuses";
    EXPECT_TRUE(SameBits(*fast, ref.image)) << what;
    return true;
  }
  // Left to OpenCV: DecodeLinearImage then fails with the same message or reads the same.
  const Outcome got = DecodeWith(io::DecodeLinearImage, bytes);
  EXPECT_EQ(got.error, ref.error) << what;
  EXPECT_TRUE(SameBits(got.image, ref.image)) << what;
  return false;
}

// The mask's fast path against cv::imdecode(IMREAD_GRAYSCALE), what DecodePhotometricSample
// used before: whatever the fast path reads, OpenCV reads the same.
bool ExpectSameMaskAsOpenCv(const std::string& bytes, const std::string& what) {
  const std::optional<cv::Mat> fast = io::DecodePngGrey8(bytes);
  if (!fast) return false;
  const cv::Mat ref = cv::imdecode(cv::Mat(1, int(bytes.size()), CV_8UC1,
                                           const_cast<char*>(bytes.data())),
                                   cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(ref.empty()) << what << ": the fast path decoded a mask OpenCV refuses";
  EXPECT_TRUE(SameBits(*fast, ref)) << what;
  return true;
}

std::string Encode(const cv::Mat& image) {
  std::vector<uchar> buffer;
  EXPECT_TRUE(cv::imencode(".png", image, buffer));
  return {buffer.begin(), buffer.end()};
}

// A PNG written by libpng itself (OpenCV's writer uses the Sub filter only): `rows` are the
// image's rows as PNG stores them (16-bit samples big-endian).
struct PngSpec {
  int width = 0, height = 0, depth = 8, colour = PNG_COLOR_TYPE_RGB;
  int filters = PNG_ALL_FILTERS;
  bool interlace = false, trns = false;
};

void Append(png_structp png, png_bytep data, size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<char*>(data), n);
}

std::string EncodeWithLibpng(const PngSpec& spec, std::vector<std::vector<uint8_t>> rows) {
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    ADD_FAILURE() << "libpng could not write the test image";
    return {};
  }
  png_set_write_fn(png, &out, Append, nullptr);
  png_set_IHDR(png, info, spec.width, spec.height, spec.depth, spec.colour,
               spec.interlace ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_color palette[4] = {{0, 0, 0}, {255, 0, 0}, {0, 255, 0}, {10, 20, 30}};
  if (spec.colour == PNG_COLOR_TYPE_PALETTE) png_set_PLTE(png, info, palette, 4);
  png_color_16 transparent{0, 1, 2, 3, 4};
  png_byte alpha[2] = {0, 128};
  if (spec.trns) png_set_tRNS(png, info, alpha, spec.colour == PNG_COLOR_TYPE_PALETTE ? 2 : 0,
                              &transparent);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, spec.filters);
  png_write_info(png, info);
  std::vector<png_bytep> pointers;
  for (auto& row : rows) pointers.push_back(row.data());
  png_write_image(png, pointers.data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return out;
}

std::vector<std::vector<uint8_t>> RandomRows(int height, size_t row_bytes, uint32_t seed,
                                             int max_value = 255) {
  std::mt19937 rng(seed);
  std::vector<std::vector<uint8_t>> rows(height, std::vector<uint8_t>(row_bytes));
  // Smooth ramps plus noise, so that every filter has something to predict.
  for (int y = 0; y < height; ++y)
    for (size_t i = 0; i < row_bytes; ++i)
      rows[y][i] = uint8_t(std::min<int>(max_value, (int(i) * 3 + y * 5 + int(rng() % 9)) & 255));
  return rows;
}

TEST(PngFastDecode, EveryPixelValueConvertsExactlyAsOpenCv) {
  // All 65,536 16-bit values (and all 256 8-bit ones) through both paths, grey and RGB: the
  // scale is bit for bit OpenCV's convertTo.
  cv::Mat grey16(256, 256, CV_16UC1), grey8(16, 16, CV_8UC1);
  std::iota(grey16.begin<uint16_t>(), grey16.end<uint16_t>(), uint16_t{0});
  std::iota(grey8.begin<uint8_t>(), grey8.end<uint8_t>(), uint8_t{0});
  cv::Mat bgr16, bgr8;
  cv::merge(std::vector<cv::Mat>{grey16, 65535 - grey16, grey16.t()}, bgr16);
  cv::merge(std::vector<cv::Mat>{grey8, 255 - grey8, grey8.t()}, bgr8);
  for (const auto& [image, name] : {std::pair{grey16, "grey16"}, std::pair{grey8, "grey8"},
                                    std::pair{bgr16, "rgb16"}, std::pair{bgr8, "rgb8"}})
    EXPECT_TRUE(ExpectSameAsOpenCv(Encode(image), name)) << name << " left the fast path";
  EXPECT_TRUE(ExpectSameMaskAsOpenCv(Encode(grey8), "grey8 mask"));
  EXPECT_FALSE(io::DecodePngGrey8(Encode(grey16))) << "a 16-bit mask took the 8-bit path";
  EXPECT_FALSE(io::DecodePngGrey8(Encode(bgr8))) << "an RGB mask took the grey path";
}

TEST(PngFastDecode, EveryFilterTypeAndFormat) {
  const std::pair<int, const char*> filters[] = {
      {PNG_FILTER_NONE, "none"}, {PNG_FILTER_SUB, "sub"},     {PNG_FILTER_UP, "up"},
      {PNG_FILTER_AVG, "average"}, {PNG_FILTER_PAETH, "paeth"}, {PNG_ALL_FILTERS, "adaptive"}};
  uint32_t seed = 1;
  for (const auto& [filter, filter_name] : filters)
    for (int colour : {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_RGB})
      for (int depth : {8, 16}) {
        PngSpec spec{37, 23, depth, colour, filter};
        const size_t row_bytes = size_t(spec.width) * (colour == PNG_COLOR_TYPE_RGB ? 3 : 1) *
                                 (depth / 8);
        const std::string what = std::string(filter_name) + " colour " + std::to_string(colour) +
                                 " depth " + std::to_string(depth);
        const std::string png = EncodeWithLibpng(spec, RandomRows(spec.height, row_bytes, seed++));
        EXPECT_TRUE(ExpectSameAsOpenCv(png, what)) << what << " left the fast path";
        EXPECT_EQ(ExpectSameMaskAsOpenCv(png, what), colour == PNG_COLOR_TYPE_GRAY && depth == 8);
      }
}

TEST(PngFastDecode, LeavesOtherFormatsToOpenCv) {
  struct Case {
    PngSpec spec;
    int channels;
    const char* name;
  };
  const Case cases[] = {
      {{19, 11, 16, PNG_COLOR_TYPE_RGB, PNG_ALL_FILTERS, true}, 3, "interlaced rgb16"},
      {{19, 11, 8, PNG_COLOR_TYPE_GRAY, PNG_ALL_FILTERS, true}, 1, "interlaced grey8"},
      {{19, 11, 8, PNG_COLOR_TYPE_RGB_ALPHA}, 4, "rgba8"},
      {{19, 11, 16, PNG_COLOR_TYPE_GRAY_ALPHA}, 4, "grey-alpha16"},
      {{19, 11, 8, PNG_COLOR_TYPE_PALETTE}, 1, "palette"},
      {{19, 11, 8, PNG_COLOR_TYPE_RGB, PNG_ALL_FILTERS, false, true}, 3, "rgb8 with tRNS"},
      {{19, 11, 16, PNG_COLOR_TYPE_GRAY, PNG_ALL_FILTERS, false, true}, 2, "grey16 with tRNS"},
  };
  for (const Case& c : cases) {
    const int bytes = c.spec.depth / 8;
    const size_t row_bytes = size_t(c.spec.width) * c.channels * bytes;
    const std::string png =
        EncodeWithLibpng(c.spec, RandomRows(c.spec.height, row_bytes, 7,
                                            c.spec.colour == PNG_COLOR_TYPE_PALETTE ? 3 : 255));
    EXPECT_FALSE(ExpectSameAsOpenCv(png, c.name)) << c.name << " took the fast path";
    EXPECT_FALSE(io::DecodeLinearImage(png, "img.png", "t").empty()) << c.name;
  }
  // Bit depths below 8 (OpenCV's bilevel writer) and TIFF.
  cv::Mat bits(9, 13, CV_8UC1, cv::Scalar(0));
  bits.at<uchar>(3, 4) = 255;
  std::vector<uchar> bilevel;
  ASSERT_TRUE(cv::imencode(".png", bits, bilevel, {cv::IMWRITE_PNG_BILEVEL, 1}));
  EXPECT_FALSE(ExpectSameAsOpenCv({bilevel.begin(), bilevel.end()}, "1-bit grey"));
  std::vector<uchar> tiff;
  ASSERT_TRUE(cv::imencode(".tif", cv::Mat(5, 4, CV_16UC3, cv::Scalar(1, 2, 3)), tiff));
  EXPECT_FALSE(ExpectSameAsOpenCv({tiff.begin(), tiff.end()}, "tiff"));
}

// The captures: the tests' catalogue (io::WritePhotometricSample, as textile-synth writes) and,
// where ../shared/data is there, every PNG of the DiLiGenT objects.
TEST(PngFastDecode, TestCatalogueAndDiligentPixelsUnchanged) {
  const testing::TempDir temp("png_fast_catalogue");
  const testing::TestCatalogue cat = testing::WriteCatalogue(temp / "cat", 5, 31, 64);
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(cat.root))
    if (entry.path().extension() == ".png") {
      const std::string bytes = testing::ReadFile(entry.path());
      EXPECT_TRUE(ExpectSameAsOpenCv(bytes, entry.path().string()));
      if (entry.path().filename() == "mask.png") {
        EXPECT_TRUE(ExpectSameMaskAsOpenCv(bytes, entry.path().string()));
      }
      ++files;
    }
  EXPECT_EQ(files, 25);
  const fs::path diligent = "../shared/data/diligent";
  if (!fs::is_directory(diligent)) GTEST_SKIP() << diligent << " absent";
  int real = 0;
  for (const auto& entry : fs::recursive_directory_iterator(diligent))
    if (entry.path().extension() == ".png") {
      // The masks too: 8-bit grey (the mask path's too) and RGB.
      const std::string bytes = testing::ReadFile(entry.path());
      EXPECT_TRUE(ExpectSameAsOpenCv(bytes, entry.path().string()));
      if (entry.path().filename() == "mask.png") ExpectSameMaskAsOpenCv(bytes, entry.path().string());
      ++real;
    }
  EXPECT_GT(real, 100);
}

// Every corrupt or truncated file fails with the message it failed with before (the fast path
// leaves it to OpenCV), and a file OpenCV still reads after a mutation reads the same: random
// byte flips (caught by the chunk CRCs), the same flips with each chunk's CRC made right again
// (so that they reach the header checks, the inflate, its Adler-32 and the filters), and every
// truncation.
TEST(PngFastDecode, CorruptAndTruncatedFilesFailAsBefore) {
  const testing::TempDir temp("png_fast_corrupt");
  testing::WriteSample(temp / "s", 24, 17, 3);
  PngSpec grey{21, 9, 8, PNG_COLOR_TYPE_GRAY, PNG_ALL_FILTERS};
  const std::string sources[] = {testing::ReadFile(temp / "s" / "img0.png"),
                                 EncodeWithLibpng(grey, RandomRows(9, 21, 5))};
  std::mt19937 rng(11);
  int refused = 0, accepted = 0, fast = 0;
  for (const std::string& source : sources) {
    for (size_t cut = 0; cut < source.size(); cut += 1 + cut / 16) {
      EXPECT_FALSE(ExpectSameAsOpenCv(source.substr(0, cut), "cut at " + std::to_string(cut)));
      EXPECT_FALSE(io::DecodePngGrey8(source.substr(0, cut)));
      ++refused;
    }
    for (int trial = 0; trial < 600; ++trial) {
      std::string bytes = source;
      const int flips = 1 + int(rng() % 3);
      for (int k = 0; k < flips; ++k) bytes[8 + rng() % (bytes.size() - 8)] ^= char(1 << rng() % 8);
      if (trial % 2 == 1) {  // re-seal every chunk's CRC over what it now holds
        for (size_t pos = 8; pos + 12 <= bytes.size();) {
          const auto* p = reinterpret_cast<const uint8_t*>(bytes.data() + pos);
          const size_t length = size_t{p[0]} << 24 | size_t{p[1]} << 16 | size_t{p[2]} << 8 | p[3];
          if (length > bytes.size() - pos - 12) break;
          const uint32_t crc = libdeflate_crc32(0, p + 4, length + 4);
          for (int i = 0; i < 4; ++i) bytes[pos + 8 + length + i] = char(crc >> (24 - 8 * i));
          pos += length + 12;
        }
      }
      const Outcome ref = DecodeWith(io::DecodeLinearImageOpenCv, bytes);
      refused += !ref.error.empty();
      accepted += ref.error.empty();
      fast += ExpectSameAsOpenCv(bytes, "trial " + std::to_string(trial));
      ExpectSameMaskAsOpenCv(bytes, "mask trial " + std::to_string(trial));
    }
  }
  // Both kinds happened (the seed is fixed: 1,323 refused, 18 still read by OpenCV, 12 of them
  // by the fast path, e.g. a flipped filter type that is still a valid one).
  EXPECT_GT(refused, 1000);
  EXPECT_GT(accepted, 0);
  EXPECT_GT(fast, 0);
}

}  // namespace
}  // namespace textile
