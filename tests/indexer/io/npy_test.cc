#include "indexer/io/npy.h"

#include <filesystem>

#include <gtest/gtest.h>

namespace textile {
namespace {

TEST(Npy, RoundTripsThreeChannels) {
  cv::Mat m(5, 7, CV_32FC3);
  cv::randu(m, -3.0, 3.0);
  const auto path = std::filesystem::temp_directory_path() / "textile_npy_test.npy";
  io::WriteNpy(path, m);
  const cv::Mat back = io::ReadNpy(path);
  ASSERT_EQ(back.rows, 5);
  ASSERT_EQ(back.cols, 7);
  ASSERT_EQ(back.channels(), 3);
  EXPECT_EQ(cv::norm(m, back, cv::NORM_INF), 0.0);
  std::filesystem::remove(path);
}

TEST(Npy, HeaderIsAlignedTo64Bytes) {
  cv::Mat m = cv::Mat::ones(3, 4, CV_32FC1);
  const auto path = std::filesystem::temp_directory_path() / "textile_npy_align.npy";
  io::WriteNpy(path, m);
  EXPECT_EQ((std::filesystem::file_size(path) - 3 * 4 * 4) % 64, 0u);
  std::filesystem::remove(path);
}

TEST(Npy, RejectsTruncatedFile) {
  cv::Mat m = cv::Mat::ones(30, 40, CV_32FC1);
  const auto path = std::filesystem::temp_directory_path() / "textile_npy_trunc.npy";
  io::WriteNpy(path, m);
  std::filesystem::resize_file(path, 200);
  EXPECT_THROW(io::ReadNpy(path), std::runtime_error);
  std::filesystem::remove(path);
}

TEST(Npy, ReadsDiligentGroundTruthWhenPresent) {
  const std::filesystem::path gt = "../shared/data/diligent/ballPNG/normal_gt.npy";
  if (!std::filesystem::exists(gt)) GTEST_SKIP() << "../shared data absent";
  const cv::Mat n = io::ReadNpy(gt);
  EXPECT_EQ(n.rows, 512);
  EXPECT_EQ(n.cols, 612);
  EXPECT_EQ(n.channels(), 3);
}

}  // namespace
}  // namespace textile
