#include "indexer/io/diligent_format.h"

#include <filesystem>
#include <fstream>
#include <memory>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "indexer/core/sample_error.h"
#include "tests/testing/read_file.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_catalogue.h"

namespace textile {
namespace {
namespace fs = std::filesystem;

// A small valid 16-bit grey DiLiGenT directory with three lights.
class SampleDir : public ::testing::Test {
 protected:
  void SetUp() override {
    temp_ = std::make_unique<testing::TempDir>("sample");
    dir_ = temp_->path();
    std::ofstream names(dir_ / "filenames.txt"), lights(dir_ / "light_directions.txt");
    const char* dirs[] = {"0 0 1", "0.5 0 0.866", "0 0.5 0.866"};
    for (int i = 0; i < 3; ++i) {
      const std::string name = "img" + std::to_string(i) + ".png";
      cv::imwrite((dir_ / name).string(), cv::Mat(6, 8, CV_16UC1, cv::Scalar(1000 * (i + 1))));
      names << name << "\n";
      lights << dirs[i] << "\n";
    }
  }
  void ExpectErrorContaining(const std::string& text) {
    try {
      io::ReadPhotometricSample(dir_, "s1");
      FAIL() << "expected SampleError containing '" << text << "'";
    } catch (const SampleError& e) {
      EXPECT_EQ(e.sample(), "s1");
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  }

  std::unique_ptr<testing::TempDir> temp_;
  fs::path dir_;
};

TEST_F(SampleDir, ReadsSixteenBitGreyAsLinearRgb) {
  const PhotometricSample s = io::ReadPhotometricSample(dir_, "s1");
  ASSERT_EQ(s.num_lights(), 3);
  EXPECT_EQ(s.width(), 8);
  EXPECT_EQ(s.height(), 6);
  EXPECT_NEAR(s.images[1].at<cv::Vec3f>(0, 0)[2], 2000.0 / 65535.0, 1e-7);
  EXPECT_NEAR(cv::norm(s.light_directions[1]), 1.0, 1e-12);
  EXPECT_EQ(s.light_intensities[0], cv::Vec3d(1, 1, 1));
  EXPECT_EQ(cv::countNonZero(s.mask), 48);
}

TEST_F(SampleDir, MissingImageNamesTheFile) {
  fs::remove(dir_ / "img1.png");
  ExpectErrorContaining("missing image img1.png");
}

TEST_F(SampleDir, TruncatedImageIsCorrupt) {
  fs::resize_file(dir_ / "img2.png", 40);  // IHDR whole (33 bytes), the pixels cut off
  ExpectErrorContaining("corrupt or unreadable image img2.png");
}

TEST_F(SampleDir, ImageCutShortInItsHeader) {
  fs::resize_file(dir_ / "img2.png", 20);
  ExpectErrorContaining("image img2.png is cut short in its header");
}

TEST_F(SampleDir, ImagesOfDifferentSizes) {
  cv::imwrite((dir_ / "img2.png").string(), cv::Mat(7, 8, CV_16UC1, cv::Scalar(5)));
  ExpectErrorContaining("image size mismatch");
}

TEST_F(SampleDir, LightCountMismatch) {
  std::ofstream(dir_ / "light_directions.txt") << "0 0 1\n0 1 1\n";
  ExpectErrorContaining("light count mismatch");
}

TEST_F(SampleDir, ZeroLightVector) {
  std::ofstream(dir_ / "light_directions.txt") << "0 0 1\n0 0 0\n0 1 1\n";
  ExpectErrorContaining("zero direction");
}

TEST_F(SampleDir, NanLightVector) {
  std::ofstream(dir_ / "light_directions.txt") << "0 0 1\nnan 0 1\n0 1 1\n";
  ExpectErrorContaining("light_directions.txt line 2: 'nan' is not a finite number");
}

// Strict numbers: every field whole ("1.5x" was read as 1.5 by std::stod), three per line.
struct BadLightLine {
  const char* file;
  const char* line;
  const char* message;
};
class LightFileLines : public SampleDir, public ::testing::WithParamInterface<BadLightLine> {};

TEST_P(LightFileLines, AreRefusedNamingTheSampleTheFileAndTheLine) {
  const BadLightLine bad = GetParam();
  const std::string good = std::string(bad.file) == "light_directions.txt" ? "0 0 1" : "1 1 1";
  std::ofstream(dir_ / bad.file) << good << "\n\n" << bad.line << "\n" << good << "\n";
  try {
    io::ReadPhotometricSample(dir_, "s1");
    FAIL() << "'" << bad.line << "' was accepted";
  } catch (const SampleError& e) {
    const std::string expected = std::string("sample 's1': ") + bad.file + " line 3: " + bad.message;
    EXPECT_EQ(std::string(e.what()).rfind(expected, 0), 0u) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Strict, LightFileLines,
    ::testing::Values(BadLightLine{"light_directions.txt", "1.5x 0 1", "'1.5x' is not a finite number"},
                      BadLightLine{"light_directions.txt", "0.5 0,1 1", "'0,1' is not a finite number"},
                      BadLightLine{"light_directions.txt", "0 0 1e999", "'1e999' is not a finite number"},
                      BadLightLine{"light_directions.txt", "0 0", "expected three numbers, got 2"},
                      BadLightLine{"light_directions.txt", "0 0 1 0", "expected three numbers, got 4"},
                      BadLightLine{"light_intensities.txt", "1 1 one", "'one' is not a finite number"},
                      BadLightLine{"light_intensities.txt", "1 -inf 1", "'-inf' is not a finite number"}));

TEST_F(SampleDir, LightFilesTakeSignsExponentsTabsAndCrlf) {
  std::ofstream(dir_ / "light_directions.txt") << "+0 -0.0 1e0\r\n0.5\t0 8.66e-1\r\n0 .5 0.866\n";
  const PhotometricSample s = io::ReadPhotometricSample(dir_, "s1");
  ASSERT_EQ(s.num_lights(), 3);
  EXPECT_NEAR(s.light_directions[1][0], 0.5 / std::hypot(0.5, 0.866), 1e-12);
  EXPECT_NEAR(s.light_directions[2][1], 0.5 / std::hypot(0.5, 0.866), 1e-12);
}

TEST_F(SampleDir, EmptyMask) {
  cv::imwrite((dir_ / "mask.png").string(), cv::Mat::zeros(6, 8, CV_8UC1));
  ExpectErrorContaining("mask.png is empty");
}

TEST_F(SampleDir, IntensityCountMismatch) {
  std::ofstream(dir_ / "light_intensities.txt") << "1 1 1\n";
  ExpectErrorContaining("light intensities");
}

TEST(PhotometricSample, PlainImageIsAlbedoOnly) {
  const testing::TempDir dir("plain");
  const fs::path path = dir / "plain.png";
  cv::Mat bgr(4, 5, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::imwrite(path.string(), bgr);
  const PhotometricSample s = io::ReadPhotometricSample(path, "plain");
  EXPECT_TRUE(s.albedo_only);
  ASSERT_EQ(s.images.size(), 1u);
  // R, G, B order: the red channel is the BGR image's third.
  EXPECT_NEAR(s.images[0].at<cv::Vec3f>(0, 0)[0], 30 / 255.0, 1e-6);
}

void ExpectSameFiles(const io::SampleFiles& got, const io::SampleFiles& want) {
  EXPECT_EQ(got.path, want.path);
  EXPECT_EQ(got.single_image, want.single_image);
  EXPECT_EQ(got.image_names, want.image_names);
  ASSERT_EQ(got.files.size(), want.files.size());
  for (size_t i = 0; i < want.files.size(); ++i) {
    EXPECT_EQ(got.files[i].name, want.files[i].name);
    EXPECT_EQ(got.files[i].bytes, want.files[i].bytes) << want.files[i].name;
  }
}

// The indexer reads sample after sample into one SampleFiles, reusing its buffers: whatever it
// held before (a larger or smaller sample, more or fewer files, a plain image, a failed read), the
// files read are a fresh read's.
TEST(SampleFiles, ReadingIntoUsedFilesIsAFreshRead) {
  const testing::TempDir dir("reuse");
  testing::WriteSample(dir / "large", 48, 40, 1, 6);
  testing::WriteSample(dir / "small", 16, 12, 2, 3);
  cv::imwrite((dir / "plain.png").string(), cv::Mat(4, 5, CV_8UC3, cv::Scalar(10, 20, 30)));
  io::SampleFiles files;
  for (const char* name : {"large", "small", "large", "plain.png", "small", "missing", "large"}) {
    const fs::path path = dir / name;
    if (std::string(name) == "missing") {
      EXPECT_THROW(io::ReadSampleFiles(path, name, &files), SampleError);
      continue;
    }
    io::ReadSampleFiles(path, name, &files);
    ExpectSameFiles(files, io::ReadSampleFiles(path, name));
  }
}

TEST(PhotometricSample, MissingPathIsAnError) {
  EXPECT_THROW(io::ReadPhotometricSample("/nonexistent/textile", "x"), SampleError);
}

// Real data: skipped when ../shared/data/diligent is absent, failed when it is there without the
// ball.
TEST(PhotometricSample, ReadsDiligentBallWhenPresent) {
  const fs::path diligent = "../shared/data/diligent";
  if (!fs::is_directory(diligent)) GTEST_SKIP() << diligent << " absent";
  const fs::path ball = diligent / "ballPNG";
  ASSERT_TRUE(fs::is_directory(ball)) << ball << " missing";
  const PhotometricSample s = io::ReadPhotometricSample(ball, "ball");
  EXPECT_EQ(s.num_lights(), 96);
  EXPECT_EQ(s.width(), 612);
  EXPECT_EQ(s.height(), 512);
  EXPECT_GT(cv::countNonZero(s.mask), 10000);
}

}  // namespace
}  // namespace textile

namespace textile {
namespace {

TEST(PhotometricSampleWriter, RoundTripsThroughTheReader) {
  PhotometricSample s;
  s.id = "rt";
  for (int i = 0; i < 3; ++i) {
    cv::Mat image(5, 6, CV_32FC3, cv::Scalar(0.1 * (i + 1), 0.2, 0.3));
    s.images.push_back(image);
    s.filenames.push_back("i" + std::to_string(i) + ".png");
    s.light_directions.push_back(cv::normalize(cv::Vec3d(i == 0, i == 1, 1)));
    s.light_intensities.push_back({1.0, 1.5, 2.0});
  }
  s.mask = cv::Mat(5, 6, CV_8UC1, cv::Scalar(255));
  s.mask.at<uchar>(0, 0) = 0;
  const testing::TempDir temp("writer_rt");
  const fs::path dir = temp / "rt";
  io::WritePhotometricSample(dir, s);
  const PhotometricSample back = io::ReadPhotometricSample(dir, "rt");
  ASSERT_EQ(back.num_lights(), 3);
  EXPECT_NEAR(back.images[2].at<cv::Vec3f>(1, 1)[0], 0.3, 1.0 / 65535);
  EXPECT_NEAR(back.light_intensities[1][2], 2.0, 1e-9);
  EXPECT_NEAR(cv::norm(back.light_directions[1] - s.light_directions[1]), 0.0, 1e-8);
  EXPECT_EQ(cv::countNonZero(back.mask), 29);
  EXPECT_EQ(back.filenames, s.filenames);
  // Light files exactly as written: "%.9g" triples, one line per image.
  EXPECT_EQ(testing::ReadFile(dir / "light_intensities.txt"), "1 1.5 2\n1 1.5 2\n1 1.5 2\n");
}

TEST(PhotometricSampleWriter, RefusesAnImageWithoutALight) {
  PhotometricSample s;
  s.id = "short";
  s.images = {cv::Mat(2, 2, CV_32FC3, cv::Scalar::all(0.5)), cv::Mat(2, 2, CV_32FC3)};
  s.filenames = {"a.png", "b.png"};
  s.light_directions = {{0, 0, 1}};
  const testing::TempDir temp("writer_short");
  EXPECT_THROW(io::WritePhotometricSample(temp / "short", s), std::invalid_argument);
}

TEST(PhotometricSampleWriter, QuantisesToSixteenBitBgr) {
  cv::Mat rgb(1, 2, CV_32FC3);
  rgb.at<cv::Vec3f>(0, 0) = {1.0f, 0.5f, 0.0f};
  rgb.at<cv::Vec3f>(0, 1) = {1.5f, -0.2f, 1.0f / 65535};  // clipped, and rounded to nearest
  const cv::Mat out = io::QuantiseToPng16(rgb);
  ASSERT_EQ(out.type(), CV_16UC3);
  EXPECT_EQ(out.at<cv::Vec3w>(0, 0), cv::Vec3w(0, 32768, 65535));
  EXPECT_EQ(out.at<cv::Vec3w>(0, 1), cv::Vec3w(1, 0, 65535));
}

}  // namespace
}  // namespace textile

namespace textile {
namespace {

// TIFF and PNG, 8 and 16 bits, grey and RGB all read as linear RGB in [0, 1].
struct Format {
  const char* extension;
  int type;
  double full_scale;
};
class ImageFormats : public ::testing::TestWithParam<Format> {};

TEST_P(ImageFormats, ReadsAsLinearRgb) {
  const Format f = GetParam();
  const testing::TempDir dir("format");
  const std::filesystem::path path = dir / ("image" + std::to_string(f.type) + f.extension);
  cv::Mat image(4, 5, f.type, cv::Scalar::all(0.25 * f.full_scale));
  if (image.channels() == 3) image.setTo(cv::Scalar(0.1 * f.full_scale, 0.2 * f.full_scale, 0.3 * f.full_scale));
  ASSERT_TRUE(cv::imwrite(path.string(), image));
  const cv::Mat rgb = io::ReadLinearImage(path, "fmt");
  ASSERT_EQ(rgb.type(), CV_32FC3);
  const cv::Vec3f v = rgb.at<cv::Vec3f>(2, 3);
  if (image.channels() == 1) {
    EXPECT_NEAR(v[0], 0.25, 2.0 / f.full_scale);
    EXPECT_EQ(v[0], v[2]);
  } else {
    EXPECT_NEAR(v[0], 0.3, 2.0 / f.full_scale);  // BGR on disk's third channel is red
    EXPECT_NEAR(v[2], 0.1, 2.0 / f.full_scale);
  }
}

INSTANTIATE_TEST_SUITE_P(PngAndTiff, ImageFormats,
                         ::testing::Values(Format{".png", CV_8UC1, 255}, Format{".png", CV_16UC3, 65535},
                                           Format{".tiff", CV_16UC1, 65535}, Format{".tif", CV_8UC3, 255},
                                           Format{".tiff", CV_16UC3, 65535}));

}  // namespace
}  // namespace textile
