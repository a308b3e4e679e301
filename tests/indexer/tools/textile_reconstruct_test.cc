// textile-reconstruct end to end: outputs on a valid sample, clear errors and no output on bad ones.
#include <filesystem>
#include <fstream>
#include <memory>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "indexer/io/npy.h"
#include "indexer/io/diligent_format.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/synthetic_capture.h"
#include "tests/testing/temp_dir.h"

namespace textile {
namespace {
namespace fs = std::filesystem;

testing::CommandResult RunTool(std::vector<std::string> args) {
  args.insert(args.begin(), std::string(TEXTILE_BINARY_DIR) + "/bin/textile-reconstruct");
  testing::CommandOptions options;
  options.merge_stderr = true;
  return testing::RunCommand(args, options);
}

class ReconstructTool : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = std::make_unique<testing::TempDir>("reconstruct_tool");
    sample_ = root_->path() / "weave1";
    textile::testing::Heightfield field;
    const auto capture = textile::testing::Capture(field, textile::testing::RingOfLights(4, 40), {});
    io::WritePhotometricSample(sample_, capture);
    out_ = root_->path() / "out";
  }

  std::unique_ptr<testing::TempDir> root_;
  fs::path sample_, out_;
};

TEST_F(ReconstructTool, WritesEveryMapAndASummary) {
  const auto run = RunTool({sample_.string(), "--out", out_.string(), "--integrator", "dct"});
  ASSERT_TRUE(testing::ExitedWith(run, 0));
  for (const char* name : {"normal.npy", "albedo.npy", "p.npy", "q.npy", "gradient.npy", "height.npy",
                           "albedo.png", "normalmap.png", "maps.json"})
    EXPECT_TRUE(fs::exists(out_ / name)) << name;
  EXPECT_NE(run.out.find("4 lights"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("condition"), std::string::npos);
  const cv::Mat normal = io::ReadNpy(out_ / "normal.npy");
  EXPECT_EQ(normal.channels(), 3);
  EXPECT_NEAR(cv::norm(normal.at<cv::Vec3f>(10, 10)), 1.0, 1e-5);
  const cv::Mat normalmap = cv::imread((out_ / "normalmap.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(normalmap.channels(), 4);
  EXPECT_FALSE(fs::exists(out_ / ".partial"));
}

// --estimate-intensities: a capture whose lights were unequal but whose light_intensities.txt
// says ones; the summary reports both, and the estimate finds the hidden ones.
TEST_F(ReconstructTool, EstimatesHiddenIntensitiesAndReportsThemBesideTheGivenOnes) {
  auto capture = textile::testing::Capture(textile::testing::Heightfield{},
                                           textile::testing::RingOfLights(10, 40), {});
  const std::vector<double> hidden = {0.7, 1.3, 0.9, 1.1, 1.0, 0.8, 1.2, 0.95, 1.05, 1.0};
  for (size_t i = 0; i < hidden.size(); ++i) capture.images[i] *= hidden[i] * 0.8;
  io::WritePhotometricSample(sample_, capture);  // light_intensities.txt: ones
  std::ofstream(root_->path() / "manifest.jsonl") << "{\"id\": \"weave1\", \"path\": \"weave1\"}\n";
  const auto run = RunTool({"--list", (root_->path() / "manifest.jsonl").string(), "--out",
                            out_.string(), "--estimate-intensities"});
  ASSERT_TRUE(testing::ExitedWith(run, 0)) << run.out;
  EXPECT_NE(run.out.find("intensities estimated in"), std::string::npos) << run.out;
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(out_ / "summary.json"));
  EXPECT_TRUE(summary["estimate_intensities"].get<bool>());
  const nlohmann::json& li = summary["results"][0]["light_intensities"];
  ASSERT_EQ(li["given"].size(), hidden.size());
  ASSERT_EQ(li["estimated"].size(), hidden.size());
  double mean = 0;
  for (double h : hidden) mean += h / hidden.size();
  for (size_t i = 0; i < hidden.size(); ++i) {
    EXPECT_DOUBLE_EQ(li["given"][i][1].get<double>(), 1.0);
    EXPECT_NEAR(li["estimated"][i][1].get<double>(), hidden[i] / mean, 0.005) << "light " << i;
  }
}

TEST_F(ReconstructTool, CorruptImageFailsWithCauseAndLeavesNoOutput) {
  fs::resize_file(sample_ / "2.png", 30);
  const auto run = RunTool({sample_.string(), "--out", out_.string()});
  EXPECT_TRUE(testing::ExitedWith(run, 1));
  EXPECT_NE(run.out.find("sample 'weave1'"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("corrupt"), std::string::npos) << run.out;
  EXPECT_FALSE(fs::exists(out_ / "normal.npy"));
}

TEST_F(ReconstructTool, CoplanarLightsAreRefused) {
  std::ofstream(sample_ / "light_directions.txt") << "1 0 0\n0 1 0\n-1 0 0\n0 -1 0\n";
  const auto run = RunTool({sample_.string(), "--out", out_.string()});
  EXPECT_TRUE(testing::ExitedWith(run, 1));
  EXPECT_NE(run.out.find("condition number"), std::string::npos) << run.out;
  EXPECT_FALSE(fs::exists(out_ / "normal.npy"));
}

TEST_F(ReconstructTool, MalformedLightNumberIsRefusedNamingSampleFileAndLine) {
  std::ofstream(sample_ / "light_directions.txt", std::ios::trunc)
      << "0.64 0 0.77\n1.5x 0 1\n-0.64 0 0.77\n0 -0.64 0.77\n";
  const auto run = RunTool({sample_.string(), "--out", out_.string()});
  EXPECT_TRUE(testing::ExitedWith(run, 1));
  EXPECT_NE(run.out.find("sample 'weave1': light_directions.txt line 2: '1.5x' is not a finite "
                         "number"),
            std::string::npos)
      << run.out;
  EXPECT_FALSE(fs::exists(out_ / "normal.npy"));
}

TEST_F(ReconstructTool, PlainImageIsAlbedoOnly) {
  const fs::path image = root_->path() / "photo.png";
  cv::imwrite(image.string(), cv::Mat(16, 24, CV_8UC3, cv::Scalar(40, 80, 120)));
  const auto run = RunTool({image.string(), "--out", out_.string()});
  ASSERT_TRUE(testing::ExitedWith(run, 0));
  EXPECT_TRUE(fs::exists(out_ / "albedo.npy"));
  EXPECT_FALSE(fs::exists(out_ / "normal.npy"));
  EXPECT_NE(run.out.find("albedo-only"), std::string::npos) << run.out;
}

TEST_F(ReconstructTool, UnknownMethodIsAUsageError) {
  const auto run = RunTool({sample_.string(), "--out", out_.string(), "--ps-method", "l1"});
  EXPECT_TRUE(testing::ExitedWithFailure(run));
  EXPECT_NE(run.out.find("method"), std::string::npos) << run.out;
}

}  // namespace
}  // namespace textile
