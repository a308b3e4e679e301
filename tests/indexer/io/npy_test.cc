#include "indexer/io/npy.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/testing/temp_dir.h"

namespace textile {
namespace {

TEST(Npy, RoundTripsThreeChannels) {
  cv::Mat m(5, 7, CV_32FC3);
  cv::randu(m, -3.0, 3.0);
  const testing::TempDir temp("npy_round_trip");
  const auto path = temp / "m.npy";
  io::WriteNpy(path, m);
  const cv::Mat back = io::ReadNpy(path);
  ASSERT_EQ(back.rows, 5);
  ASSERT_EQ(back.cols, 7);
  ASSERT_EQ(back.channels(), 3);
  EXPECT_EQ(cv::norm(m, back, cv::NORM_INF), 0.0);
}

TEST(Npy, HeaderIsAlignedTo64Bytes) {
  cv::Mat m = cv::Mat::ones(3, 4, CV_32FC1);
  const testing::TempDir temp("npy_align");
  const auto path = temp / "m.npy";
  io::WriteNpy(path, m);
  EXPECT_EQ((std::filesystem::file_size(path) - 3 * 4 * 4) % 64, 0u);
}

TEST(Npy, RejectsTruncatedFile) {
  cv::Mat m = cv::Mat::ones(30, 40, CV_32FC1);
  const testing::TempDir temp("npy_truncated");
  const auto path = temp / "m.npy";
  io::WriteNpy(path, m);
  std::filesystem::resize_file(path, 200);
  EXPECT_THROW(io::ReadNpy(path), std::runtime_error);
}

// Header numbers are read whole: a shape entry with trailing garbage ("5x") or a shape larger
// than the data the file holds is refused before anything is allocated for it.
TEST(Npy, RefusesBadShapeNumbers) {
  const testing::TempDir temp("npy_shape");
  const auto path = temp / "m.npy";
  const auto rewrite = [&](const std::string& from, const std::string& to) {
    io::WriteNpy(path, cv::Mat::ones(5, 7, CV_32FC3));
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    std::string head(128, '\0');
    f.read(head.data(), head.size());
    const size_t at = head.find(from);
    ASSERT_NE(at, std::string::npos) << head;
    ASSERT_EQ(from.size(), to.size());  // the header keeps its length
    f.seekp(static_cast<std::streamoff>(at));
    f.write(to.data(), to.size());
  };
  rewrite("(5, 7, 3)", "(5, 7, 3)");
  EXPECT_EQ(io::ReadNpy(path).rows, 5);
  rewrite("(5, 7, 3)", "(5x,7, 3)");
  EXPECT_THROW(io::ReadNpy(path), std::runtime_error);
  rewrite("(5, 7, 3)", "(5, 7.,3)");
  EXPECT_THROW(io::ReadNpy(path), std::runtime_error);
  rewrite("(5, 7, 3)", "(9, 7, 3)");  // more rows than the data holds
  EXPECT_THROW(io::ReadNpy(path), std::runtime_error);
}

// Real data: skipped when ../shared/data/diligent is absent, failed when it is there without the
// ball's ground truth.
TEST(Npy, ReadsDiligentGroundTruthWhenPresent) {
  const std::filesystem::path diligent = "../shared/data/diligent";
  if (!std::filesystem::is_directory(diligent)) GTEST_SKIP() << diligent << " absent";
  const std::filesystem::path gt = diligent / "ballPNG/normal_gt.npy";
  ASSERT_TRUE(std::filesystem::exists(gt)) << gt << " missing";
  const cv::Mat n = io::ReadNpy(gt);
  EXPECT_EQ(n.rows, 512);
  EXPECT_EQ(n.cols, 612);
  EXPECT_EQ(n.channels(), 3);
}

}  // namespace
}  // namespace textile
