// Run under mpirun by work_queue_test: one RunCoordinator (rank 0) and RunWorker (other ranks)
// over `--tasks` tasks, and on rank 0 one JSON line saying what arrived.
//   work_queue_check --tasks N [--prefetch P] [--coordinator-works 0|1] [--max-chunk C]
//                    [--slow-rank R --slow-ms M] [--side-jobs S]
// Each task's result is "INDEX RANK " followed by (INDEX % 7) * 20000 bytes of 'x' (messages of
// many sizes, some over 100 kB), a chunk's results one per line; rank R sleeps M ms per task (a
// slow node). With --side-jobs, rank 0 offers S side jobs ("side K" and (K % 5) * 30000 bytes),
// one on every third look, also after the tasks are done (settle waits for every answer); a
// worker answers "K RANK LENGTH".
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <mpi.h>

#include "indexer/index/work_queue.h"

namespace {

std::string Payload(int64_t index, int rank) {
  return std::to_string(index) + " " + std::to_string(rank) + " " +
         std::string(static_cast<size_t>(index % 7) * 20000, 'x');
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int64_t tasks = 0;
  int slow_rank = -1, slow_ms = 0, side_count = 0;
  textile::index::WorkQueueOptions options;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const long value = std::atol(argv[i + 1]);
    if (flag == "--tasks") tasks = value;
    else if (flag == "--prefetch") options.prefetch = static_cast<int>(value);
    else if (flag == "--coordinator-works") options.coordinator_works = value != 0;
    else if (flag == "--max-chunk") options.max_chunk = value;
    else if (flag == "--slow-rank") slow_rank = static_cast<int>(value);
    else if (flag == "--slow-ms") slow_ms = static_cast<int>(value);
    else if (flag == "--side-jobs") side_count = static_cast<int>(value);
  }
  auto process = [&](int64_t begin, int64_t end) {
    std::string message;
    for (int64_t index = begin; index < end; ++index) {
      if (rank == slow_rank) std::this_thread::sleep_for(std::chrono::milliseconds(slow_ms));
      message += (index > begin ? "\n" : "") + Payload(index, rank);
    }
    return message;
  };

  auto side_job = [](int k) {
    return "side " + std::to_string(k) + " " + std::string(static_cast<size_t>(k % 5) * 30000, 'y');
  };
  textile::index::SideJobs side;
  int offered = 0, looks = 0, closes = 0, side_corrupt = 0;
  std::vector<int> answered(static_cast<size_t>(side_count), 0);
  std::vector<int> answered_by(size, 0);
  side.take = [&]() -> std::optional<std::string> {
    if (offered >= side_count || ++looks % 3 != 0) return std::nullopt;
    return side_job(offered++);
  };
  side.done = [&](std::string answer) {
    int k = -1, from = -1;
    long long length = -1;
    if (std::sscanf(answer.c_str(), "%d %d %lld", &k, &from, &length) != 3 || k < 0 ||
        k >= side_count || from <= 0 || from >= size ||
        length != static_cast<long long>(side_job(k).size())) {
      ++side_corrupt;
      return;
    }
    ++answered[k];
    ++answered_by[from];
  };
  side.close = [&] { ++closes; };
  side.settle = [&] {
    return offered == side_count &&
           std::count(answered.begin(), answered.end(), 0) == 0;
  };
  side.run = [&](const std::string& job) {
    return std::to_string(std::atoi(job.c_str() + 5)) + " " + std::to_string(rank) + " " +
           std::to_string(job.size());
  };
  const textile::index::SideJobs* side_jobs = side_count > 0 ? &side : nullptr;

  if (rank == 0) {
    const std::thread::id main_thread = std::this_thread::get_id();
    std::vector<int> seen(static_cast<size_t>(tasks), 0), per_rank(size, 0);
    int64_t results = 0, messages = 0, corrupt = 0, off_main_thread = 0, ticks = 0;
    textile::index::RunCoordinator(
        tasks, MPI_COMM_WORLD, options, process,
        [&](std::string message) {
          ++messages;
          off_main_thread += std::this_thread::get_id() != main_thread;
          for (size_t at = 0; at <= message.size();) {
            const size_t line_end = std::min(message.find('\n', at), message.size());
            const std::string result = message.substr(at, line_end - at);
            at = line_end + 1;
            ++results;
            const int64_t index = std::atoll(result.c_str());
            const int from = std::atoi(result.c_str() + result.find(' ') + 1);
            if (index < 0 || index >= tasks || from < 0 || from >= size ||
                result != Payload(index, from)) {
              ++corrupt;
              continue;
            }
            ++seen[index];
            ++per_rank[from];
          }
        },
        [&] { ++ticks; }, side_jobs);
    int64_t missing = 0, duplicates = 0;
    for (int count : seen) missing += count == 0, duplicates += count > 1 ? count - 1 : 0;
    std::string ranks = "[", side_ranks = "[";
    for (int r = 0; r < size; ++r) ranks += (r ? ", " : "") + std::to_string(per_rank[r]);
    for (int r = 0; r < size; ++r) side_ranks += (r ? ", " : "") + std::to_string(answered_by[r]);
    int64_t side_missing = 0, side_duplicates = 0;
    for (int count : answered) side_missing += count == 0, side_duplicates += count > 1;
    std::printf(
        "{\"ranks\": %d, \"tasks\": %lld, \"results\": %lld, \"missing\": %lld, "
        "\"duplicates\": %lld, \"corrupt\": %lld, \"off_main_thread\": %lld, \"ticks\": %lld, "
        "\"messages\": %lld, \"per_rank\": %s], \"side_missing\": %lld, "
        "\"side_duplicates\": %lld, \"side_corrupt\": %d, \"side_closes\": %d, "
        "\"side_per_rank\": %s]}\n",
        size, static_cast<long long>(tasks), static_cast<long long>(results),
        static_cast<long long>(missing), static_cast<long long>(duplicates),
        static_cast<long long>(corrupt), static_cast<long long>(off_main_thread),
        static_cast<long long>(ticks), static_cast<long long>(messages), ranks.c_str(),
        static_cast<long long>(side_missing), static_cast<long long>(side_duplicates),
        side_corrupt, closes, side_ranks.c_str());
  } else {
    textile::index::RunWorker(MPI_COMM_WORLD, options, process, side_jobs);
  }
  MPI_Finalize();
  return 0;
}
