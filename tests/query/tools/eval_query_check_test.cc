// The report's figures through the service (docs/evaluation.md) end to end on tiny sets:
// deploy/eval_query_check.sh writes the sets with textile-eval, indexes the gallery with
// textile-index, starts textile-query-server on port 0, sends every query with textile-query --list
// --json and scores the lines with textile-eval-check against textile-eval's results.json. A
// Brodatz-like folder (gallery 0 deg, rotated queries) and a KTH-like one (all against all) must
// give equal figures for every ranking of the report; a results.json whose figure was changed must
// make the check fail.
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/testing/command_runner.h"
#include "tests/testing/procedural_texture.h"
#include "tests/testing/temp_dir.h"

namespace textile {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
const fs::path kScript = fs::path(TEXTILE_SOURCE_DIR) / "deploy" / "eval_query_check.sh";

// Classes that share most of their waves (a common base texture, one albedo wave and one height
// wave of their own), so that the rankings are not all perfect; each image turned by
// rotation_deg, its frequencies scaled by `scale`, with read noise: an 8-bit grey image.
cv::Mat GreyTexture(uint32_t class_seed, int side, double rotation_deg, double scale,
                    uint32_t noise_seed) {
  testing::ProceduralTexture t = testing::RandomTexture(7);
  const testing::ProceduralTexture own = testing::RandomTexture(class_seed);
  t.albedo[0] = own.albedo[0];
  t.height[0] = own.height[0];
  for (auto* waves : {&t.albedo, &t.height})
    for (testing::Wave& w : *waves) w.frequency *= scale;
  const Surface s = testing::RenderTexture(t, side, side, rotation_deg, "t");
  cv::Mat grey, noise(side, side, CV_32F), out;
  cv::cvtColor(s.albedo, grey, cv::COLOR_RGB2GRAY);
  cv::theRNG().state = noise_seed;
  cv::randn(noise, 0, 0.08);
  grey += noise;
  grey.convertTo(out, CV_8U, 255);
  return out;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class EvalQueryCheck : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir("eval_query_check");
    uint32_t noise = 1;
    // Brodatz-like: 3 textures scanned at 0, 30 and 90 deg, 256 x 256 (4 tiles of 128 each).
    for (uint32_t t = 0; t < 3; ++t)
      for (int angle : {0, 30, 90}) {
        const fs::path dir = dir_->path() / "brodatz" / ("D" + std::to_string(t + 1));
        fs::create_directories(dir);
        char name[64];
        std::snprintf(name, sizeof name, "tex%u.%03d.tiff", t, angle);
        ASSERT_TRUE(cv::imwrite((dir / name).string(), GreyTexture(10 + t, 256, angle, 1, noise++)));
      }
    // KTH-like: 3 classes of 4 images of 72 x 72 at other rotations and scales.
    for (uint32_t c = 0; c < 3; ++c)
      for (int i = 0; i < 4; ++i) {
        const fs::path dir = dir_->path() / "kth" / ("class" + std::to_string(c));
        fs::create_directories(dir);
        ASSERT_TRUE(cv::imwrite((dir / ("im" + std::to_string(i) + ".png")).string(),
                                GreyTexture(20 + c, 72, 37.0 * i, 0.8 + 0.15 * i, noise++)));
      }
    // The report's retrieval figures of these sets and their replay through the service, once.
    all_ = new testing::CommandResult(Check({"--all"}));
  }
  static void TearDownTestSuite() {
    delete all_;
    delete dir_;
  }

  static testing::CommandResult Check(const std::vector<std::string>& extra) {
    std::string line = "env BIN=" TEXTILE_BINARY_DIR "/bin bash " + kScript.string() + " --out " +
                       (dir_->path() / "check").string() + " --brodatz " +
                       (dir_->path() / "brodatz").string() + " --kth " +
                       (dir_->path() / "kth").string();
    for (const std::string& e : extra) line += " " + e;
    testing::CommandOptions options;
    options.merge_stderr = true;
    options.timeout_s = 600;
    return testing::RunShellCommand(line + " 2>&1", options);
  }
  static testing::TempDir* dir_;
  static testing::CommandResult* all_;
};
testing::TempDir* EvalQueryCheck::dir_ = nullptr;
testing::CommandResult* EvalQueryCheck::all_ = nullptr;

TEST_F(EvalQueryCheck, ThroughTheServiceEqualsTheReportAndAChangedFigureFails) {
  const testing::CommandResult& r = *all_;
  ASSERT_TRUE(testing::ExitedWith(r, 0)) << r.out;
  EXPECT_NE(r.out.find("eval_query_check: every ranking equal"), std::string::npos) << r.out;
  // Every row of each set was replayed and scored: one "equal" line per distinct table.
  json results = json::parse(std::ifstream(dir_->path() / "check" / "eval" / "results.json"));
  std::set<std::string> rows;
  for (const json& row : results["retrieval"])
    rows.insert(row["set"].get<std::string>() + " " + row["table"].get<std::string>());
  EXPECT_GE(rows.size(), 2u * 11);  // 10 stored tables and the default fused ranking per set
  // Rankings that differ: an equality of perfect scores would check little.
  std::set<double> maps;
  for (const json& row : results["retrieval"]) maps.insert(row["map"].get<double>());
  EXPECT_GE(maps.size(), 8u);
  EXPECT_LT(*maps.begin(), 0.9);
  EXPECT_EQ(Count(r.out, "): equal"), int(rows.size())) << r.out;
  EXPECT_EQ(Count(r.out, "DIFFERENT"), 0);
  // The default fused ranking went through textile-query without --method.
  EXPECT_EQ(Count(r.out, "the default fused ranking"), 2) << r.out;
  // Brodatz: 3 x 4 gallery tiles, 3 x 2 x 4 rotated queries; KTH-like: 12 against 12.
  EXPECT_NE(r.out.find("brodatz-rotated: 12 gallery samples, 24 queries"), std::string::npos);
  EXPECT_NE(r.out.find("kth-tips: 12 gallery samples, 12 queries (all against all"),
            std::string::npos);

  // The same replay against the report's figures with one mAP moved by 0.001 must fail.
  results = json::parse(std::ifstream(dir_->path() / "check" / "eval" / "results.json"));
  bool changed = false;
  for (json& row : results["retrieval"])
    if (row["set"] == "kth-tips" && row["method"] == "fused" && row["data"] == "albedo") {
      row["map"] = row["map"].get<double>() + 0.001;
      changed = true;
    }
  ASSERT_TRUE(changed);
  const fs::path tampered = dir_->path() / "tampered.json";
  std::ofstream(tampered) << results.dump();
  const auto changed_run = Check({"--results", tampered.string()});
  const std::string& out = changed_run.out;
  EXPECT_TRUE(testing::ExitedWith(changed_run, 1)) << out;
  EXPECT_EQ(Count(out, "): DIFFERENT"), 1) << out;  // that row; the other three agree
  EXPECT_EQ(Count(out, "): equal"), 3) << out;
  EXPECT_NE(out.find("eval_query_check: DIFFERENT"), std::string::npos) << out;
}

}  // namespace
}  // namespace textile
