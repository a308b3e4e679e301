// The slab-parallel reconstruction against the serial one: real mpirun with 1-4 ranks.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "indexer/io/diligent_format.h"
#include "indexer/photometric/reconstruct_error.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/mpi_test_util.h"
#include "tests/testing/synthetic_capture.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_catalogue.h"

namespace textile::photometric {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

json RunCheck(int ranks, const std::vector<std::string>& args) {
  std::vector<std::string> program = {TEXTILE_DIST_CHECK};
  program.insert(program.end(), args.begin(), args.end());
  const auto r = testing::RunCommand(testing::MpiRun(ranks, program));
  EXPECT_TRUE(testing::ExitedWith(r, 0));
  return json::parse(r.out, nullptr, false);
}

// 12 lights at slant 45, noise 0.002, cropped to width x height (not periodic then). Image 3 is
// recorded 40 % too dark in its top 60 % of rows and image 7 in its top 20 %: over the whole
// sample only image 3 is inconsistent (image 7's median residual is a clean pixel's), but a slab
// of the top rows alone would find image 7 inconsistent too, and one of the bottom rows neither,
// so a per-slab decision differs from the serial one on every rank count above 1.
void WriteTwelveLightSample(const fs::path& dir, int width, int height) {
  testing::Heightfield field;
  field.size = std::max(width, height);
  testing::CaptureOptions options;
  options.noise_sigma = 0.002;
  PhotometricSample sample =
      testing::Capture(field, testing::RingOfLights(12, 45), options, "twelve");
  for (cv::Mat& image : sample.images) image = image(cv::Rect(0, 0, width, height)).clone();
  sample.mask = sample.mask(cv::Rect(0, 0, width, height)).clone();
  sample.images[3].rowRange(0, height * 6 / 10) *= 0.6;
  sample.images[7].rowRange(0, height * 2 / 10) *= 0.6;
  io::WritePhotometricSample(dir, sample);
}

void ExpectEqualToSerial(const json& j, int ranks) {
  ASSERT_TRUE(j.contains("ranks")) << j.dump();
  EXPECT_EQ(j["ranks"], ranks);
  EXPECT_GT(j["height_range"].get<double>(), 0.5) << j.dump();  // a real surface, not zeros
  EXPECT_LT(j["max_height_diff"].get<double>(), 1e-5) << j.dump();
  // The solve is per pixel and every decision over the whole sample is shared: identical.
  EXPECT_EQ(j["max_normal_diff"].get<double>(), 0.0) << j.dump();
  EXPECT_EQ(j["max_albedo_diff"].get<double>(), 0.0) << j.dump();
  EXPECT_EQ(j["max_p_diff"].get<double>(), 0.0) << j.dump();
  EXPECT_EQ(j["max_q_diff"].get<double>(), 0.0) << j.dump();
  EXPECT_EQ(j["max_gradient_diff"].get<double>(), 0.0) << j.dump();
  EXPECT_EQ(j["mask_diff"], 0);
  EXPECT_EQ(j["pixels"][0], j["pixels"][1]);
  EXPECT_NEAR(j["rms"][0].get<double>(), j["rms"][1].get<double>(), 1e-9);
  EXPECT_NEAR(j["rejected"][0].get<double>(), j["rejected"][1].get<double>(), 1e-9);
  EXPECT_EQ(j["condition"][0], j["condition"][1]);
  EXPECT_EQ(j["dropped"][0], j["dropped"][1]) << j.dump();
}

struct Case {
  int ranks;
  int width, height;
  const char* integrator;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.ranks << " ranks, " << c.width << "x" << c.height << ", " << c.integrator;
}

std::string CaseName(const ::testing::TestParamInfo<Case>& info) {
  return std::to_string(info.param.ranks) + "ranks_" + std::to_string(info.param.width) + "x" +
         std::to_string(info.param.height) + "_" + info.param.integrator;
}

// Four lights, least squares: the sinusoid catalogue of the index tests, odd sizes.
class DistributedFourLights : public ::testing::TestWithParam<Case> {};

TEST_P(DistributedFourLights, LeastSquaresMatchesSerialReconstruct) {
  const Case c = GetParam();
  const testing::TempDir temp("dist_four");
  const fs::path dir = temp / "s";
  testing::WriteSample(dir, c.width, c.height, 4);
  const json j = RunCheck(c.ranks, {dir.string(), c.integrator, "ls"});
  ExpectEqualToSerial(j, c.ranks);
}

INSTANTIATE_TEST_SUITE_P(Ranks, DistributedFourLights,
                         ::testing::Values(Case{1, 48, 40, "fc"}, Case{2, 48, 40, "fc"},
                                           Case{3, 37, 50, "fc"}, Case{4, 64, 33, "fc"},
                                           Case{2, 40, 31, "dct"}),
                         CaseName);

// Twelve lights, robust: the whole-image check runs and drops image 3, decided over all slabs.
class DistributedTwelveLights : public ::testing::TestWithParam<Case> {};

TEST_P(DistributedTwelveLights, RobustDropsTheSameImageAsSerialAndMatchesIt) {
  const Case c = GetParam();
  const testing::TempDir temp("dist_twelve");
  const fs::path dir = temp / "s";
  WriteTwelveLightSample(dir, c.width, c.height);
  const json j = RunCheck(c.ranks, {dir.string(), c.integrator, "robust"});
  ExpectEqualToSerial(j, c.ranks);
  EXPECT_EQ(j["dropped"][1], json::array({3})) << "the serial solve should drop image 3 only";
}

INSTANTIATE_TEST_SUITE_P(Ranks, DistributedTwelveLights,
                         ::testing::Values(Case{1, 48, 48, "fc"}, Case{2, 48, 48, "fc"},
                                           Case{3, 41, 50, "fc"}, Case{4, 48, 44, "fc"},
                                           Case{3, 48, 40, "dct"}),
                         CaseName);

// --estimate-intensities over slabs: the intensities come from sums over every slab, so they and
// the surface equal the serial solve's up to the order of those sums.
class DistributedSemiCalibrated : public ::testing::TestWithParam<int> {};

TEST_P(DistributedSemiCalibrated, EstimatesTheSerialIntensitiesAndSurface) {
  const testing::TempDir temp("dist_semi");
  const fs::path dir = temp / "s";
  WriteTwelveLightSample(dir, 48, 44);
  const json j = RunCheck(GetParam(), {dir.string(), "fc", "robust", "estimate"});
  ASSERT_TRUE(j.contains("ranks")) << j.dump();
  EXPECT_EQ(j["estimated"], json::array({12, 12})) << j.dump();
  EXPECT_LT(j["max_intensity_diff"].get<double>(), 1e-6) << j.dump();
  EXPECT_LT(j["max_normal_diff"].get<double>(), 1e-4) << j.dump();
  EXPECT_LT(j["max_height_diff"].get<double>(), 1e-3) << j.dump();
  EXPECT_EQ(j["mask_diff"], 0) << j.dump();
}

INSTANTIATE_TEST_SUITE_P(Ranks, DistributedSemiCalibrated, ::testing::Values(1, 3));

// The radix select behind the whole-sample medians equals std::nth_element on the pooled values.
class DistributedSelect : public ::testing::TestWithParam<int> {};

TEST_P(DistributedSelect, EqualsNthElementOfThePooledValues) {
  const json j = RunCheck(GetParam(), {"--select"});
  ASSERT_TRUE(j.contains("mismatches")) << j.dump();
  EXPECT_EQ(j["ranks"], GetParam());
  EXPECT_EQ(j["selects"], 5 * 5 * GetParam());
  EXPECT_EQ(j["mismatches"], 0);
}

INSTANTIATE_TEST_SUITE_P(Ranks, DistributedSelect, ::testing::Values(1, 2, 3, 4));

// A refusal agreed by every rank: coplanar lights fail with the typed cause, no rank hangs.
TEST(DistributedErrors, IllConditionedLightsFailOnEveryRankWithTheirCause) {
  const testing::TempDir temp("dist_coplanar");
  const fs::path dir = temp / "s";
  testing::WriteSample(dir, 32, 32, 1);
  std::ofstream(dir / "light_directions.txt", std::ios::trunc)
      << "1 0 0\n0 1 0\n-1 0 0\n0 -1 0\n";
  const auto r = testing::RunCommand(
      testing::MpiRun(3, {TEXTILE_DIST_CHECK, dir.string(), "fc", "ls"}));
  ASSERT_TRUE(testing::ExitedWith(r, 3));
  const json j = json::parse(r.out, nullptr, false);
  ASSERT_TRUE(j.contains("failure")) << r.out;
  EXPECT_EQ(j["failure"], static_cast<int>(ReconstructFailure::kIllConditioned));
  EXPECT_NE(j["error"].get<std::string>().find("condition number"), std::string::npos);
}

}  // namespace
}  // namespace textile::photometric
