// textile-reconstruct end to end: outputs on a valid sample, clear errors and no output on bad ones.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "indexer/io/npy.h"
#include "indexer/io/diligent_format.h"
#include "tests/testing/synthetic_capture.h"

namespace textile {
namespace {
namespace fs = std::filesystem;

struct ToolRun {
  int status;
  std::string output;
};

ToolRun RunTool(const std::string& args) {
  const std::string command = std::string(TEXTILE_BINARY_DIR) + "/bin/textile-reconstruct " + args + " 2>&1";
  ToolRun run{0, ""};
  FILE* pipe = popen(command.c_str(), "r");
  std::array<char, 512> buffer;
  while (fgets(buffer.data(), buffer.size(), pipe)) run.output += buffer.data();
  run.status = pclose(pipe);
  return run;
}

class ReconstructTool : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("textile_rt_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    sample_ = root_ / "weave1";
    fs::create_directories(sample_);
    textile::testing::Heightfield field;
    const auto capture = textile::testing::Capture(field, textile::testing::RingOfLights(4, 40), {});
    io::WritePhotometricSample(sample_, capture);
    out_ = root_ / "out";
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_, sample_, out_;
};

TEST_F(ReconstructTool, WritesEveryMapAndASummary) {
  const ToolRun run = RunTool(sample_.string() + " --out " + out_.string() + " --integrator dct");
  ASSERT_EQ(run.status, 0) << run.output;
  for (const char* name : {"normal.npy", "albedo.npy", "p.npy", "q.npy", "gradient.npy", "height.npy",
                           "albedo.png", "normalmap.png", "maps.json"})
    EXPECT_TRUE(fs::exists(out_ / name)) << name;
  EXPECT_NE(run.output.find("4 lights"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("condition"), std::string::npos);
  const cv::Mat normal = io::ReadNpy(out_ / "normal.npy");
  EXPECT_EQ(normal.channels(), 3);
  EXPECT_NEAR(cv::norm(normal.at<cv::Vec3f>(10, 10)), 1.0, 1e-5);
  const cv::Mat normalmap = cv::imread((out_ / "normalmap.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(normalmap.channels(), 4);
  EXPECT_FALSE(fs::exists(out_ / ".partial"));
}

TEST_F(ReconstructTool, CorruptImageFailsWithCauseAndLeavesNoOutput) {
  fs::resize_file(sample_ / "2.png", 30);
  const ToolRun run = RunTool(sample_.string() + " --out " + out_.string());
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.output.find("sample 'weave1'"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("corrupt"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(out_ / "normal.npy"));
}

TEST_F(ReconstructTool, CoplanarLightsAreRefused) {
  std::ofstream(sample_ / "light_directions.txt") << "1 0 0\n0 1 0\n-1 0 0\n0 -1 0\n";
  const ToolRun run = RunTool(sample_.string() + " --out " + out_.string());
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.output.find("condition number"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(out_ / "normal.npy"));
}

TEST_F(ReconstructTool, PlainImageIsAlbedoOnly) {
  const fs::path image = root_ / "photo.png";
  cv::imwrite(image.string(), cv::Mat(16, 24, CV_8UC3, cv::Scalar(40, 80, 120)));
  const ToolRun run = RunTool(image.string() + " --out " + out_.string());
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_TRUE(fs::exists(out_ / "albedo.npy"));
  EXPECT_FALSE(fs::exists(out_ / "normal.npy"));
  EXPECT_NE(run.output.find("albedo-only"), std::string::npos) << run.output;
}

TEST_F(ReconstructTool, UnknownMethodIsAUsageError) {
  const ToolRun run = RunTool(sample_.string() + " --out " + out_.string() + " --ps-method l1");
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.output.find("method"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace textile
