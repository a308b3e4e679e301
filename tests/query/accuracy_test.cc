// Issue 8's accuracy goals for the default fused ranking on the real sets of ../shared/data
// (README "Fusion"), measured by textile-fusion-study with the query library's fusion. Each
// case skips when its data set is absent and fails when it is present but yields no figures.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace textile::query {
namespace {

namespace fs = std::filesystem;
const fs::path kTool = fs::path(TEXTILE_BINARY_DIR) / "bin" / "textile-fusion-study";
const fs::path kData = "../shared/data";

class Accuracy : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "textile_accuracy_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The default albedo fusion's figures on one set ("--brodatz DIR" or "--kth DIR").
  nlohmann::json DefaultFigures(const std::string& set_args) {
    const fs::path json_path = dir_ / "study.json";
    const int status = std::system((kTool.string() + " " + set_args +
                                    " --tables defaults --greedy-units 0 --json " +
                                    json_path.string() + " > /dev/null 2> " +
                                    (dir_ / "err.txt").string())
                                       .c_str());
    std::ifstream err(dir_ / "err.txt");
    const std::string errors{std::istreambuf_iterator<char>(err), {}};
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << errors;
    if (!fs::exists(json_path)) return {};
    const nlohmann::json study = nlohmann::json::parse(std::ifstream(json_path));
    for (const auto& f : study["sets"][0]["fused"])
      if (f["name"] == "default_albedo" && f["scale"] == "median") return f;
    return {};
  }
  fs::path dir_;
};

// Gallery = the 0 deg tiles, queries = the 1248 rotated tiles (../shared/README.md).
TEST_F(Accuracy, RotatedBrodatzMeetsTheGoal) {
  if (!fs::is_directory(kData / "brodatz-rotated")) GTEST_SKIP() << "no brodatz-rotated";
  const nlohmann::json f = DefaultFigures("--brodatz " + (kData / "brodatz-rotated").string());
  ASSERT_FALSE(f.is_null());
  std::printf("brodatz default: P@1 %.3f mAP %.3f\n", f["p_at_1"].get<double>(),
              f["map"].get<double>());
  EXPECT_GE(f["p_at_1"].get<double>(), 0.97);  // measured 0.996
  EXPECT_GE(f["map"].get<double>(), 0.90);     // measured 0.917
}

// All 810 images against all, the query left out.
TEST_F(Accuracy, KthTipsMeetsTheGoal) {
  if (!fs::is_directory(kData / "kth-tips-gray")) GTEST_SKIP() << "no kth-tips-gray";
  const nlohmann::json f = DefaultFigures("--kth " + (kData / "kth-tips-gray").string());
  ASSERT_FALSE(f.is_null());
  std::printf("kth-tips default: P@1 %.3f mAP %.3f\n", f["p_at_1"].get<double>(),
              f["map"].get<double>());
  EXPECT_GE(f["map"].get<double>(), 0.50);  // measured 0.505
}

}  // namespace
}  // namespace textile::query
