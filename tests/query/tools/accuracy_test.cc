// The accuracy goals of the default fused ranking on the real sets of ../shared/data
// (docs/evaluation.md, "Fused rankings"), measured by textile-fusion-study with the query library's
// fusion. Each case skips when its data set is absent and fails when it is present but yields no
// figures.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/command_runner.h"
#include "tests/testing/temp_dir.h"

namespace textile::query {
namespace {

namespace fs = std::filesystem;
const fs::path kTool = fs::path(TEXTILE_BINARY_DIR) / "bin" / "textile-fusion-study";
const fs::path kData = "../shared/data";

class Accuracy : public ::testing::Test {
 protected:
  // The default albedo fusion's figures on one set (flag "--brodatz" or "--kth", directory).
  nlohmann::json DefaultFigures(const std::string& flag, const fs::path& data) {
    const fs::path json_path = dir_ / "study.json";
    textile::testing::CommandOptions options;
    options.timeout_s = 600;
    const auto r = textile::testing::RunCommand(
        {kTool.string(), flag, data.string(), "--tables", "defaults", "--greedy-units", "0",
         "--json", json_path.string()},
        options);
    EXPECT_TRUE(textile::testing::ExitedWith(r, 0));
    if (!fs::exists(json_path)) return {};
    const nlohmann::json study = nlohmann::json::parse(std::ifstream(json_path));
    for (const auto& f : study["sets"][0]["fused"]) {
      if (f["name"] != "default_albedo" || f["scale"] != "median") continue;
      std::printf("%s default: P@1 %.3f mAP %.3f\n", flag.c_str(), f["p_at_1"].get<double>(),
                  f["map"].get<double>());
      return f;
    }
    return {};
  }
  textile::testing::TempDir dir_{"accuracy"};
};

// Gallery = the 0 deg tiles, queries = the 1248 rotated tiles (the data set's protocol).
TEST_F(Accuracy, RotatedBrodatzMeetsTheGoal) {
  if (!fs::is_directory(kData / "brodatz-rotated")) GTEST_SKIP() << "no brodatz-rotated";
  const nlohmann::json f = DefaultFigures("--brodatz", kData / "brodatz-rotated");
  ASSERT_FALSE(f.is_null());
  EXPECT_GE(f["p_at_1"].get<double>(), 0.99);  // measured 0.998
  EXPECT_GE(f["map"].get<double>(), 0.95);     // measured 0.965
}

// All 810 images against all, the query left out.
TEST_F(Accuracy, KthTipsMeetsTheGoal) {
  if (!fs::is_directory(kData / "kth-tips-gray")) GTEST_SKIP() << "no kth-tips-gray";
  const nlohmann::json f = DefaultFigures("--kth", kData / "kth-tips-gray");
  ASSERT_FALSE(f.is_null());
  EXPECT_GE(f["map"].get<double>(), 0.52);  // measured 0.533
}

}  // namespace
}  // namespace textile::query
