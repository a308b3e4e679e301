// The MPI work queue under real mpirun (work_queue_check): every task once, intact results on
// rank 0's main thread, dynamic balance, the coordinator's own share, no hang without work.
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/command_runner.h"
#include "tests/testing/mpi_test_util.h"

namespace textile::index {
namespace {
using nlohmann::json;

json RunQueue(int ranks, const std::vector<std::string>& args) {
  std::vector<std::string> program = {TEXTILE_WORK_QUEUE_CHECK};
  program.insert(program.end(), args.begin(), args.end());
  testing::CommandOptions options;
  options.timeout_s = 120;  // a lost stop message would hang the queue: fail, do not wait
  const auto r = testing::RunCommand(testing::MpiRun(ranks, program), options);
  EXPECT_TRUE(testing::ExitedWith(r, 0));
  const json j = json::parse(r.out, nullptr, false);
  EXPECT_TRUE(j.contains("results")) << r.out;
  return j;
}

void ExpectEveryTaskOnceIntact(const json& j, int tasks) {
  EXPECT_EQ(j["results"], tasks) << j.dump();
  EXPECT_EQ(j["missing"], 0) << j.dump();
  EXPECT_EQ(j["duplicates"], 0) << j.dump();
  EXPECT_EQ(j["corrupt"], 0) << j.dump();
  EXPECT_EQ(j["off_main_thread"], 0) << "on_result must run on rank 0's main thread";
  const auto per_rank = j["per_rank"].get<std::vector<int>>();
  EXPECT_EQ(std::accumulate(per_rank.begin(), per_rank.end(), 0), tasks);
}

struct Case {
  int ranks, prefetch;
  bool coordinator_works;
  int max_chunk = 1;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.ranks << " ranks, prefetch " << c.prefetch
      << (c.coordinator_works ? ", rank 0 works" : ", rank 0 coordinates only") << ", chunks of "
      << c.max_chunk;
}

class WorkQueue : public ::testing::TestWithParam<Case> {};

TEST_P(WorkQueue, EveryTaskIsProcessedOnceAndItsResultArrivesIntact) {
  const Case c = GetParam();
  constexpr int kTasks = 57;
  const json j = RunQueue(c.ranks, {"--tasks", std::to_string(kTasks), "--prefetch",
                                    std::to_string(c.prefetch), "--coordinator-works",
                                    c.coordinator_works ? "1" : "0", "--max-chunk",
                                    std::to_string(c.max_chunk)});
  ExpectEveryTaskOnceIntact(j, kTasks);
  // Guided chunks: fewer messages than tasks, and single tasks at the end.
  if (c.max_chunk == 1) EXPECT_EQ(j["messages"], kTasks);
  else EXPECT_LT(j["messages"].get<int>(), kTasks) << j.dump();
  const auto per_rank = j["per_rank"].get<std::vector<int>>();
  ASSERT_EQ(per_rank.size(), static_cast<size_t>(c.ranks));
  if (c.ranks == 1) {
    EXPECT_EQ(per_rank[0], kTasks);  // alone, rank 0 always works
  } else if (!c.coordinator_works) {
    EXPECT_EQ(per_rank[0], 0) << j.dump();
  }
  EXPECT_GT(j["ticks"].get<int>(), 0);
}

INSTANTIATE_TEST_SUITE_P(Ranks, WorkQueue,
                         ::testing::Values(Case{1, 2, true}, Case{2, 1, true}, Case{3, 2, false},
                                           Case{4, 3, true}, Case{3, 2, true, 8},
                                           Case{4, 2, false, 16}),
                         [](const auto& info) {
                           return std::to_string(info.param.ranks) + "ranks_prefetch" +
                                  std::to_string(info.param.prefetch) +
                                  (info.param.coordinator_works ? "_coordinator_works" : "") +
                                  (info.param.max_chunk > 1
                                       ? "_chunks" + std::to_string(info.param.max_chunk)
                                       : "");
                         });

// Order is dynamic: a worker 100 times slower than the others is handed far fewer tasks than an
// even split would give it (a static split gives each of 3 workers 40). What it gets is bounded
// by the time the others take, not by the count, so the margin is wide on a loaded machine.
TEST(WorkQueueBalance, ASlowWorkerGetsFewerTasks) {
  constexpr int kTasks = 120;
  const json j = RunQueue(4, {"--tasks", std::to_string(kTasks), "--coordinator-works", "0",
                              "--slow-rank", "3", "--slow-ms", "200"});
  ExpectEveryTaskOnceIntact(j, kTasks);
  const auto per_rank = j["per_rank"].get<std::vector<int>>();
  ASSERT_EQ(per_rank.size(), 4u);
  EXPECT_LT(per_rank[3], kTasks / 6) << j.dump();
  EXPECT_GT(per_rank[1] + per_rank[2], kTasks - kTasks / 6) << j.dump();
}

TEST(WorkQueueEdges, NoTasksReturnsOnEveryRank) {
  const json j = RunQueue(3, {"--tasks", "0"});
  EXPECT_EQ(j["results"], 0);
  EXPECT_EQ(j["per_rank"], json::array({0, 0, 0}));
}

TEST(WorkQueueEdges, FewerTasksThanPrefetchSlots) {
  // 4 ranks x prefetch 3 = 9 worker slots for 2 tasks: the idle workers must still be stopped.
  const json j = RunQueue(4, {"--tasks", "2", "--prefetch", "3", "--coordinator-works", "0"});
  ExpectEveryTaskOnceIntact(j, 2);
}

// Side jobs (the store's compactions, remote_compaction.h): each one reaches a worker, runs
// there while the tasks go on and its answer arrives intact, also those offered after the last
// task's result (the workers wait until settle); close is said once, when the workers stop.
TEST(WorkQueueSideJobs, EveryJobRunsOnceOnAWorkerBesideTheTasks) {
  for (const bool coordinator_works : {false, true}) {
    const json j = RunQueue(3, {"--tasks", "40", "--max-chunk", "4", "--coordinator-works",
                                coordinator_works ? "1" : "0", "--side-jobs", "25"});
    ExpectEveryTaskOnceIntact(j, 40);
    EXPECT_EQ(j["side_missing"], 0) << j.dump();
    EXPECT_EQ(j["side_duplicates"], 0) << j.dump();
    EXPECT_EQ(j["side_corrupt"], 0) << j.dump();
    EXPECT_EQ(j["side_closes"], 1) << j.dump();
    const auto by = j["side_per_rank"].get<std::vector<int>>();
    EXPECT_EQ(by[0], 0);
    EXPECT_GT(by[1], 0) << "spread over the workers: " << j.dump();
    EXPECT_GT(by[2], 0) << "spread over the workers: " << j.dump();
  }
}

TEST(WorkQueueSideJobs, AloneTheCoordinatorClosesThemAtOnce) {
  const json j = RunQueue(1, {"--tasks", "5", "--side-jobs", "3"});
  ExpectEveryTaskOnceIntact(j, 5);
  EXPECT_EQ(j["side_closes"], 1) << j.dump();
  EXPECT_EQ(j["side_missing"], 3) << "no worker ran one: " << j.dump();
}

}  // namespace
}  // namespace textile::index
