// deploy/bench.sh --tiny runs every benchmark of docs/benchmarks.md at its smallest size, making
// the data each needs (the query bench's base set included), and leaves valid JSON with the
// benches' keys; deploy/bench_tables.py then rewrites exactly the marked regions of a copy of the
// page, and refuses a page without them.
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/command_runner.h"
#include "tests/testing/temp_dir.h"

namespace textile {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
const fs::path kSource = TEXTILE_SOURCE_DIR;

std::string Read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The text between <!-- bench:NAME --> and its end marker.
std::string Region(const std::string& page, const std::string& name) {
  const std::string open = "<!-- bench:" + name + " -->", close = "<!-- /bench:" + name + " -->";
  const size_t from = page.find(open), to = page.find(close);
  if (from == std::string::npos || to == std::string::npos) return "";
  return page.substr(from + open.size(), to - from - open.size());
}

// The page with every region emptied: what the rewrite must leave as it was.
std::string Outside(std::string page) {
  for (const char* name : {"index", "query", "render", "features"}) {
    const std::string region = Region(page, name);
    page.erase(page.find(region), region.size());
  }
  return page;
}

TEST(Bench, TinyRunWritesEveryBenchmarksJsonAndRewritesOnlyTheMarkedTables) {
  const testing::TempDir tmp("deploy_bench");
  const fs::path out = tmp.path() / "out";
  testing::CommandOptions options;
  options.timeout_s = 600;
  const auto r = testing::RunCommand({"env", "BUILD_DIR=" TEXTILE_BINARY_DIR,
                                      (kSource / "deploy/bench.sh").string(), "--tiny",
                                      "--no-build", "--out", out.string()},
                                     options);
  ASSERT_TRUE(testing::ExitedWith(r, 0)) << r.err;

  const json index = json::parse(Read(out / "index.json"));
  EXPECT_FALSE(index.at("runs").empty());
  EXPECT_FALSE(index.at("ceiling").empty());
  const json query = json::parse(Read(out / "query.json"));
  EXPECT_EQ(query.at("vectors"), 500);
  std::set<std::string> modes;
  for (const json& row : query.at("results")) modes.insert(row.at("mode").get<std::string>());
  EXPECT_EQ(modes, (std::set<std::string>{"brute", "exact", "approx"}));
  const json render = json::parse(Read(out / "render.json"));
  EXPECT_EQ(render.at("results").size(), 2u);  // one geometry and mode, uncached and cached
  const json features = json::parse(Read(out / "features.json"));
  EXPECT_EQ(features.at("benchmarks").size(), 2u);
  for (const char* name : {"index", "query", "render", "features"}) {
    const json run = json::parse(Read(out / (std::string(name) + ".run.json")));
    EXPECT_EQ(run.at("command").get<std::string>().rfind("build/bin/", 0), 0u) << run;
  }

  const fs::path page = tmp.path() / "benchmarks.md";
  fs::copy_file(kSource / "docs/benchmarks.md", page);
  const std::string before = Read(page);
  const auto tables = testing::RunCommand(
      {"python3", (kSource / "deploy/bench_tables.py").string(), out.string(), page.string()});
  ASSERT_TRUE(testing::ExitedWith(tables, 0)) << tables.err;
  const std::string after = Read(page);
  EXPECT_EQ(Outside(after), Outside(before));
  EXPECT_NE(Region(after, "index").find("--samples 8"), std::string::npos);
  EXPECT_NE(Region(after, "query").find("| `fused/default` |"), std::string::npos);
  EXPECT_NE(Region(after, "render").find("| plane | texture | 2 |"), std::string::npos);
  EXPECT_NE(Region(after, "features").find("`BM_BuildFilterSet/256`"), std::string::npos);

  std::ofstream(page) << "# Benchmarks\n";
  const auto refused = testing::RunCommand(
      {"python3", (kSource / "deploy/bench_tables.py").string(), out.string(), page.string()});
  EXPECT_TRUE(testing::ExitedWithFailure(refused));
  EXPECT_NE(refused.err.find("<!-- bench:index -->"), std::string::npos) << refused.err;
}

}  // namespace
}  // namespace textile
