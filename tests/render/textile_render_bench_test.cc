// textile-render-bench's --json output: exactly the pinned keys (docs/render.md), one uncached and
// one cached row per geometry and mode, with the triangle counts the service reports.
#include <set>
#include <string>
#include <tuple>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/command_runner.h"

namespace textile::render {
namespace {

TEST(TextileRenderBench, JsonHasThePinnedKeysAndARowPerConfiguration) {
  testing::CommandOptions options;
  options.timeout_s = 300;
  const auto run = testing::RunCommand({TEXTILE_BINARY_DIR "/bin/textile-render-bench", "--json", "--size", "64x48",
                                        "--geometries", "plane", "teapot", "--modes", "texture", "relief-shadow",
                                        "--repeat", "2", "--cached", "2", "--sample-size", "64"},
                                       options);
  ASSERT_TRUE(testing::ExitedWith(run, 0));
  const nlohmann::json json = nlohmann::json::parse(run.out);  // stdout is the JSON alone
  std::set<std::string> top;
  for (const auto& [key, value] : json.items()) top.insert(key);
  EXPECT_EQ(top, (std::set<std::string>{"device", "results"}));
  EXPECT_NE(json["device"].get<std::string>().find("EGL"), std::string::npos) << json["device"];
  const std::set<std::string> row_keys = {"geometry", "mode", "width", "height", "cached", "triangles", "p50_ms",
                                          "p99_ms"};
  ASSERT_EQ(json["results"].size(), 8u);
  std::set<std::tuple<std::string, std::string, bool>> seen;
  for (const auto& row : json["results"]) {
    std::set<std::string> keys;
    for (const auto& [key, value] : row.items()) keys.insert(key);
    EXPECT_EQ(keys, row_keys) << row;
    EXPECT_EQ(row["width"], 64);
    EXPECT_EQ(row["height"], 48);
    EXPECT_GT(row["p50_ms"].get<double>(), 0);
    EXPECT_GE(row["p99_ms"].get<double>(), row["p50_ms"].get<double>());
    const std::string geometry = row["geometry"];
    if (geometry == "plane") {
      EXPECT_EQ(row["triangles"], 2);
    } else {
      EXPECT_GT(row["triangles"].get<int>(), 64);  // the teapot: more than a quad per patch
    }
    seen.insert({geometry, row["mode"], row["cached"]});
  }
  EXPECT_EQ(seen.size(), 8u);
}

}  // namespace
}  // namespace textile::render
