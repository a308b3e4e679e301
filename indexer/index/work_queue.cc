#include "indexer/index/work_queue.h"

#include "indexer/index/idle_wait.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace textile::index {
namespace {

constexpr int kTagAssign = 101;  // rank 0 -> worker: int64 [begin, end), or begin -1: no more work
constexpr int kTagResult = 102;  // worker -> rank 0: result bytes (and a request for more)

}  // namespace

void RunCoordinator(int64_t num_tasks, MPI_Comm comm, const WorkQueueOptions& options,
                    const ProcessFn& process, const ResultFn& on_result, const TickFn& tick) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  std::mutex mutex;
  int64_t next = 0;
  const bool local_works = options.coordinator_works || size == 1;
  const int64_t workers = std::max(1, size - 1 + (local_works ? 1 : 0));
  auto take = [&]() -> std::array<int64_t, 2> {
    std::lock_guard<std::mutex> lock(mutex);
    if (next >= num_tasks) return {-1, -1};
    const int64_t guided = (num_tasks - next + 4 * workers - 1) / (4 * workers);
    const int64_t most = std::max<int64_t>(1, options.max_chunk);
    const int64_t chunk = std::clamp<int64_t>(guided, std::clamp<int64_t>(options.min_chunk, 1, most), most);
    const std::array<int64_t, 2> range = {next, std::min(num_tasks, next + chunk)};
    next = range[1];
    return range;
  };

  std::vector<int> outstanding(size, 0);
  std::vector<bool> stopped(size, false);
  auto assign = [&](int rank) {
    const std::array<int64_t, 2> range = take();
    if (range[0] < 0) {
      if (!stopped[rank]) {
        MPI_Send(range.data(), 2, MPI_INT64_T, rank, kTagAssign, comm);
        stopped[rank] = true;
      }
      return;
    }
    MPI_Send(range.data(), 2, MPI_INT64_T, rank, kTagAssign, comm);
    ++outstanding[rank];
  };
  for (int rank = 1; rank < size; ++rank)
    for (int k = 0; k < options.prefetch && !stopped[rank]; ++k) assign(rank);

  // The first exception of on_result, tick or the local share. It stops the hand-out (no index is
  // taken any more, so every worker is told to stop on its next result), the results still in
  // flight are received and dropped, the local thread is joined, and then it is rethrown: the
  // MPI traffic ends consistent and no joinable thread is destroyed.
  std::exception_ptr error;
  auto fail = [&](std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!error) error = e;
    next = num_tasks;
  };
  auto failed = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return error != nullptr;
  };
  auto handle = [&](std::string result) {
    if (failed()) return;
    try {
      on_result(std::move(result));
    } catch (...) {
      fail(std::current_exception());
    }
  };

  // Rank 0's own share, on a thread that never calls MPI.
  std::deque<std::string> local_results;
  std::condition_variable local_ready;  // a local result (or the local share's end)
  bool local_done = !local_works;
  std::thread local;
  if (!local_done) {
    local = std::thread([&] {
      try {
        for (auto range = take(); range[0] >= 0; range = take()) {
          std::string result = process(range[0], range[1]);
          std::lock_guard<std::mutex> lock(mutex);
          local_results.push_back(std::move(result));
          local_ready.notify_one();
        }
      } catch (...) {
        fail(std::current_exception());
      }
      std::lock_guard<std::mutex> lock(mutex);
      local_done = true;
      local_ready.notify_one();
    });
  }

  std::string buffer;
  // Up to 5 ms between looks for MPI messages when idle: each wake-up costs rank 0 a few us of
  // CPU (measured: 1,000 a second were ~10 % of its CPU per sample in the ceiling simulation),
  // and each worker has `prefetch` chunks queued, so a late look does not starve it.
  IdleBackoff backoff(5000);
  while (true) {
    bool busy = false;
    for (;;) {
      std::string result;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (local_results.empty()) break;
        result = std::move(local_results.front());
        local_results.pop_front();
      }
      handle(std::move(result));
      busy = true;
    }
    for (;;) {
      int flag = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, comm, &flag, &status);
      if (!flag) break;
      int count = 0;
      MPI_Get_count(&status, MPI_BYTE, &count);
      buffer.resize(count);
      MPI_Recv(buffer.data(), count, MPI_BYTE, status.MPI_SOURCE, kTagResult, comm,
               MPI_STATUS_IGNORE);
      --outstanding[status.MPI_SOURCE];
      assign(status.MPI_SOURCE);  // next index first, so the worker's queue stays full
      handle(buffer);
      busy = true;
    }
    if (!failed()) {
      try {
        tick();
      } catch (...) {
        fail(std::current_exception());
      }
    }
    bool finished;
    {
      std::lock_guard<std::mutex> lock(mutex);
      finished = local_done && local_results.empty();
    }
    for (int rank = 1; rank < size && finished; ++rank)
      finished = stopped[rank] && outstanding[rank] == 0;
    if (finished) break;
    if (busy) {
      backoff.Reset();
    } else {
      // Woken at once by a local result; MPI messages are looked for when the sleep ends.
      std::unique_lock<std::mutex> lock(mutex);
      const bool was_done = local_done;
      local_ready.wait_for(lock, std::chrono::microseconds(backoff.us()),
                           [&] { return !local_results.empty() || local_done != was_done; });
      backoff.Grow();
    }
  }
  if (local.joinable()) local.join();
  if (error) std::rethrow_exception(error);
}

void RunWorker(MPI_Comm comm, const WorkQueueOptions& options, const ProcessFn& process) {
  std::deque<std::array<int64_t, 2>> pending;
  bool stopped = false;
  std::array<int64_t, 2> incoming{};
  MPI_Request request;
  MPI_Irecv(incoming.data(), 2, MPI_INT64_T, 0, kTagAssign, comm, &request);
  IdleBackoff backoff;
  while (true) {
    while (!stopped) {
      int flag = 0;
      MPI_Test(&request, &flag, MPI_STATUS_IGNORE);
      if (!flag) {
        if (!pending.empty()) break;
        backoff.Sleep();
        continue;
      }
      backoff.Reset();
      if (incoming[0] < 0) {
        stopped = true;
      } else {
        pending.push_back(incoming);
        MPI_Irecv(incoming.data(), 2, MPI_INT64_T, 0, kTagAssign, comm, &request);
      }
    }
    if (pending.empty()) break;
    const std::array<int64_t, 2> range = pending.front();
    pending.pop_front();
    const std::string result = process(range[0], range[1]);
    MPI_Request send;
    MPI_Isend(result.data(), static_cast<int>(result.size()), MPI_BYTE, 0, kTagResult, comm, &send);
    WaitIdle(&send);
  }
}

}  // namespace textile::index
