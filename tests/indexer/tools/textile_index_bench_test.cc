// textile-index-bench end to end on a tiny catalogue (real textile-synth, real mpirun): --json
// prints exactly the pinned keys (docs/benchmarks.md), with numbers a run can have, and the chart
// is a PNG.
#include <filesystem>
#include <set>
#include <string>

#include <sched.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/command_runner.h"
#include "tests/testing/temp_dir.h"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::set<std::string> Keys(const json& object) {
  std::set<std::string> keys;
  for (const auto& [key, value] : object.items()) keys.insert(key);
  return keys;
}

TEST(IndexBench, JsonHasExactlyThePinnedKeysAndTheChartIsAPng) {
  const textile::testing::TempDir tmp("index_bench");
  const fs::path chart = tmp.path() / "ceiling.png";
  const auto r = textile::testing::RunCommand(
      {TEXTILE_BINARY_DIR "/bin/textile-index-bench", "--samples", "3", "--distinct", "2",
       "--sizes", "16", "--ranks", "1 2", "--ceiling-samples", "6", "--ceiling-size", "16",
       "--ceiling-ranks", "2 3", "--json", "--chart", chart.string(), "--work",
       (tmp.path() / "work").string()});
  ASSERT_TRUE(textile::testing::ExitedWith(r, 0)) << r.err;
  const json j = json::parse(r.out);  // stdout is the JSON alone; the table is on stderr
  EXPECT_EQ(Keys(j), (std::set<std::string>{"runs", "efficiency", "ceiling"}));
  ASSERT_EQ(j["runs"].size(), 2u);
  for (const json& run : j["runs"]) {
    EXPECT_EQ(Keys(run), (std::set<std::string>{"ranks", "size", "samples_per_s", "stages_ms"}));
    EXPECT_EQ(run["size"], 16);
    EXPECT_GT(run["samples_per_s"].get<double>(), 0);
    for (const char* stage : {"read", "hash", "solve", "integrate", "features", "store"})
      EXPECT_GT(run["stages_ms"][stage].get<double>(), 0) << stage;
  }
  EXPECT_GT(j["efficiency"].get<double>(), 0);
  // 2 rank counts x 3 paths: batch, sst, sst with RocksDB compacting on rank 0
  ASSERT_EQ(j["ceiling"].size(), 6u);
  std::set<std::string> paths;
  for (const json& c : j["ceiling"]) {
    EXPECT_EQ(Keys(c), (std::set<std::string>{"ranks", "path", "samples_per_s"}));
    EXPECT_GT(c["samples_per_s"].get<double>(), 0);
    paths.insert(c["path"].get<std::string>());
  }
  EXPECT_EQ(paths, (std::set<std::string>{"batch", "sst", "sst_compactions_on_writer"}));
  EXPECT_NE(r.err.find("ceiling ratio sst / batch"), std::string::npos) << r.err;
  // 1 and 2 ranks with 2+ cores to run on (the bench's `nproc`): the machine's own bound beside
  // the efficiency; none with one core.
  cpu_set_t cores;
  ASSERT_EQ(sched_getaffinity(0, sizeof(cores), &cores), 0);
  EXPECT_EQ(r.err.find("two 1-rank jobs at once, one per core") != std::string::npos,
            CPU_COUNT(&cores) >= 2)
      << r.err;
  ASSERT_TRUE(fs::exists(chart));
  EXPECT_GT(fs::file_size(chart), 1000u);
}

}  // namespace
