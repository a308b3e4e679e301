#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/mpi_test_util.h"
#include "tests/testing/test_catalogue.h"

namespace textile::index {
namespace {
namespace fs = std::filesystem;

struct Case {
  int ranks;
  int width, height;
  const char* integrator;
};

class DistributedReconstruct : public ::testing::TestWithParam<Case> {};

// The FFTW-MPI path must give the serial path's surface (tolerance 1e-5 in height, pixels).
TEST_P(DistributedReconstruct, MatchesSerialReconstruct) {
  const Case c = GetParam();
  const fs::path dir = fs::temp_directory_path() /
                       ("textile_dist_" + std::to_string(c.ranks) + "_" + std::to_string(c.width) +
                        "x" + std::to_string(c.height) + c.integrator);
  fs::remove_all(dir);
  testing::WriteSample(dir, c.width, c.height, 4);
  const auto r = testing::Run(testing::MpiRun(c.ranks) + TEXTILE_DIST_CHECK + " " + dir.string() +
                              " " + c.integrator);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["ranks"], c.ranks);
  EXPECT_GT(j["height_range"].get<double>(), 0.5);  // a real surface, not all zeros
  EXPECT_LT(j["max_height_diff"].get<double>(), 1e-5) << r.output;
  EXPECT_EQ(j["max_normal_diff"].get<double>(), 0.0) << r.output;  // per-pixel solve: identical
  EXPECT_EQ(j["max_albedo_diff"].get<double>(), 0.0);
  EXPECT_EQ(j["max_gradient_diff"].get<double>(), 0.0);
  EXPECT_EQ(j["mask_diff"], 0);
  EXPECT_EQ(j["pixels"][0], j["pixels"][1]);
  EXPECT_NEAR(j["rms"][0].get<double>(), j["rms"][1].get<double>(), 1e-9);
  EXPECT_NEAR(j["rejected"][0].get<double>(), j["rejected"][1].get<double>(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(
    Ranks, DistributedReconstruct,
    ::testing::Values(Case{1, 48, 40, "fc"}, Case{2, 48, 40, "fc"}, Case{3, 37, 50, "fc"},
                      Case{4, 64, 33, "fc"}, Case{2, 40, 31, "dct"}),
    [](const auto& info) {
      return std::to_string(info.param.ranks) + "ranks_" + std::to_string(info.param.width) + "x" +
             std::to_string(info.param.height) + "_" + info.param.integrator;
    });

}  // namespace
}  // namespace textile::index
