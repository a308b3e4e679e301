// textile-eval end to end: on a small textile-synth catalogue its retrieval figures must equal
// textile-fusion-study's for the same samples; a short synthetic run must write every chart the
// report names and repeat its figures from the seed.
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/command_runner.h"
#include "tests/testing/temp_dir.h"

namespace textile {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
const fs::path kBin = fs::path(TEXTILE_BINARY_DIR) / "bin";

json ReadJson(const fs::path& path) { return json::parse(std::ifstream(path)); }

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Every image the report links exists and is a PNG.
void ExpectLinkedImages(const fs::path& dir, int at_least) {
  const std::string md = ReadText(dir / "report.md");
  const std::regex link(R"(!\[[^\]]*\]\(([^)]+\.png)\))");
  int n = 0;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), link); it != std::sregex_iterator();
       ++it, ++n) {
    const fs::path png = dir / (*it)[1].str();
    ASSERT_TRUE(fs::exists(png)) << png;
    std::ifstream in(png, std::ios::binary);
    char magic[4] = {};
    in.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << png;
  }
  EXPECT_GE(n, at_least);
}

TEST(EvalTool, CatalogueFiguresEqualTheFusionStudys) {
  testing::TempDir dir("eval_tool");
  const fs::path cat = dir / "cat";
  ASSERT_TRUE(testing::ExitedWith(
      testing::RunCommand({(kBin / "textile-synth").string(), "--out", cat.string(), "--size",
                           "48", "--classes", "3", "--rotations", "0,90", "--random-rotations",
                           "1", "--lights", "4", "--seed", "5", "-q"}),
      0));
  const fs::path out = dir / "report";
  const auto eval = testing::RunCommand(
      {(kBin / "textile-eval").string(), "--out", out.string(), "--skip-synthetic", "--catalogue",
       (cat / "manifest.jsonl").string(), "--threads", "2", "--timed-items", "1"});
  ASSERT_TRUE(testing::ExitedWith(eval, 0)) << eval.err;
  const fs::path study_path = dir / "study.json";
  ASSERT_TRUE(testing::ExitedWith(
      testing::RunCommand({(kBin / "textile-fusion-study").string(), "--catalogue",
                           (cat / "manifest.jsonl").string(), "--threads", "2", "--greedy-units",
                           "1", "--json", study_path.string()}),
      0));
  const json results = ReadJson(out / "results.json");
  const json study = ReadJson(study_path);
  std::map<std::string, json> tables;
  for (const json& t : study["sets"][0]["tables"]) tables[t["table"]] = t;
  int compared = 0;
  bool fused = false;
  for (const json& row : results["retrieval"]) {
    EXPECT_EQ(row["set"], "cat");
    for (const char* key : {"method", "data", "p_at_1", "map", "extract_ms", "query_ms",
                            "vector_bytes"})
      EXPECT_TRUE(row.contains(key)) << key;
    EXPECT_GT(row["vector_bytes"].get<int>(), 0) << row;
    EXPECT_GT(row["query_ms"].get<double>(), 0) << row;
    if (row["method"] == "fused") {
      if (row["data"] == "photometric") {
        fused = true;
        for (const json& f : study["sets"][0]["fused"]) {
          if (f["name"] == "default_photometric" && f["scale"] == "median") {
            EXPECT_NEAR(row["map"].get<double>(), f["map"].get<double>(), 1e-12);
          }
        }
      }
      continue;
    }
    const std::string table = row["table"];
    ASSERT_TRUE(tables.count(table)) << table;
    EXPECT_NEAR(row["map"].get<double>(), tables[table]["map"].get<double>(), 1e-12) << table;
    EXPECT_NEAR(row["p_at_1"].get<double>(), tables[table]["p_at_1"].get<double>(), 1e-12);
    ++compared;
  }
  EXPECT_EQ(compared, 36);  // 12 methods x 3 data types
  EXPECT_TRUE(fused);
  // The first sample was timed: its tables carry extraction times.
  EXPECT_GT(results["retrieval"][0]["extract_ms"].get<double>(), 0);
  ExpectLinkedImages(out, 3);  // mAP against the three costs
  EXPECT_TRUE(fs::exists(out / "speed_accuracy.csv"));
}

TEST(EvalTool, SyntheticRunRepeatsFromItsSeed) {
  testing::TempDir dir("eval_tool_synthetic");
  json first;
  for (int run = 0; run < 2; ++run) {
    const fs::path out = dir / ("run" + std::to_string(run));
    const auto eval = testing::RunCommand(
        {(kBin / "textile-eval").string(), "--out", out.string(), "--quick", "--seed", "7",
         "--thesis-textiles", "3", "--thesis-size", "48", "--sweep-size", "48", "--sweep-classes",
         "3", "--threads", "2"});
    ASSERT_TRUE(testing::ExitedWith(eval, 0)) << eval.err;
    json results = ReadJson(out / "results.json");
    ASSERT_TRUE(results.contains("stability"));
    for (json& row : results["retrieval"])
      for (const char* timing : {"extract_ms", "query_ms"}) row.erase(timing);
    results.erase("command");
    results.erase("integration");           // holds timings
    results.erase("smallest_within_1pct");  // "least CPU" depends on timings
    for (json& p : results["photometric"]) p.erase("solve_ms");
    if (run == 0) {
      first = results;
      ExpectLinkedImages(out, 20);
      const std::string md = ReadText(out / "report.md");
      EXPECT_NE(md.find("Table 11"), std::string::npos);
      EXPECT_NE(md.find("Breaking point"), std::string::npos);
    } else {
      EXPECT_TRUE(results == first) << json::diff(first, results).dump(1);
    }
  }
}

}  // namespace
}  // namespace textile
