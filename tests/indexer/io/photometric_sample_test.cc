#include "indexer/io/diligent_format.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "indexer/io/diligent_format.h"
#include "indexer/core/sample_error.h"

namespace textile {
namespace {
namespace fs = std::filesystem;

// A small valid 16-bit grey DiLiGenT directory with three lights.
class SampleDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("textile_sample_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream names(dir_ / "filenames.txt"), lights(dir_ / "light_directions.txt");
    const char* dirs[] = {"0 0 1", "0.5 0 0.866", "0 0.5 0.866"};
    for (int i = 0; i < 3; ++i) {
      const std::string name = "img" + std::to_string(i) + ".png";
      cv::imwrite((dir_ / name).string(), cv::Mat(6, 8, CV_16UC1, cv::Scalar(1000 * (i + 1))));
      names << name << "\n";
      lights << dirs[i] << "\n";
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  void ExpectErrorContaining(const std::string& text) {
    try {
      io::ReadPhotometricSample(dir_, "s1");
      FAIL() << "expected SampleError containing '" << text << "'";
    } catch (const SampleError& e) {
      EXPECT_EQ(e.sample(), "s1");
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  }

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
  fs::resize_file(dir_ / "img2.png", 20);
  ExpectErrorContaining("corrupt or unreadable image img2.png");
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
  ExpectErrorContaining("non-finite");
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
  const fs::path path = fs::temp_directory_path() / "textile_plain.png";
  cv::Mat bgr(4, 5, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::imwrite(path.string(), bgr);
  const PhotometricSample s = io::ReadPhotometricSample(path, "plain");
  EXPECT_TRUE(s.albedo_only);
  ASSERT_EQ(s.images.size(), 1u);
  // R, G, B order: the red channel is the BGR image's third.
  EXPECT_NEAR(s.images[0].at<cv::Vec3f>(0, 0)[0], 30 / 255.0, 1e-6);
  fs::remove(path);
}

TEST(PhotometricSample, MissingPathIsAnError) {
  EXPECT_THROW(io::ReadPhotometricSample("/nonexistent/textile", "x"), SampleError);
}

TEST(PhotometricSample, ReadsDiligentBallWhenPresent) {
  const fs::path ball = "../shared/data/diligent/ballPNG";
  if (!fs::exists(ball)) GTEST_SKIP() << "../shared data absent";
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
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "textile_writer_rt";
  std::filesystem::remove_all(dir);
  io::WritePhotometricSample(dir, s);
  const PhotometricSample back = io::ReadPhotometricSample(dir, "rt");
  ASSERT_EQ(back.num_lights(), 3);
  EXPECT_NEAR(back.images[2].at<cv::Vec3f>(1, 1)[0], 0.3, 1.0 / 65535);
  EXPECT_NEAR(back.light_intensities[1][2], 2.0, 1e-9);
  EXPECT_NEAR(cv::norm(back.light_directions[1] - s.light_directions[1]), 0.0, 1e-8);
  EXPECT_EQ(cv::countNonZero(back.mask), 29);
  std::filesystem::remove_all(dir);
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
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("textile_format" + std::to_string(f.type) + f.extension);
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
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(PngAndTiff, ImageFormats,
                         ::testing::Values(Format{".png", CV_8UC1, 255}, Format{".png", CV_16UC3, 65535},
                                           Format{".tiff", CV_16UC1, 65535}, Format{".tif", CV_8UC3, 255},
                                           Format{".tiff", CV_16UC3, 65535}));

}  // namespace
}  // namespace textile
