#include "indexer/core/parallel_for.h"

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace textile {
namespace {

TEST(ParallelFor, RunsEveryIndexOnceOnAtMostTheThreadsAsked) {
  for (int threads : {1, 3, 8}) {
    std::vector<std::atomic<int>> runs(100);
    std::mutex mutex;
    std::set<std::thread::id> ids;
    ParallelFor(runs.size(), threads, [&](size_t i) {
      ++runs[i];
      std::lock_guard lock(mutex);
      ids.insert(std::this_thread::get_id());
    });
    for (size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i], 1) << i;
    EXPECT_LE(ids.size(), size_t(threads));
  }
  int calls = 0;
  ParallelFor(0, 4, [&](size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelFor, RethrowsTheFirstErrorAfterEveryThreadStopped) {
  std::atomic<int> running{0}, after{0};
  EXPECT_THROW(ParallelFor(1000, 4,
                           [&](size_t i) {
                             ++running;
                             if (i == 10) throw std::runtime_error("item 10");
                             --running;
                           }),
               std::runtime_error);
  // Only the throwing call is left counted: no thread is still inside fn once it returned.
  EXPECT_EQ(running, 1);
  ParallelFor(3, 2, [&](size_t) { ++after; });
  EXPECT_EQ(after, 3);
}

}  // namespace
}  // namespace textile
