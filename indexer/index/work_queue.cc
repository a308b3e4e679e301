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

// rank 0 -> worker: int64 [begin, end); {-1, -1}: no more work; {-2, n}: a side job of n bytes
// follows on kTagSideJob (on one tag, so that a worker told to stop has no side job in flight).
constexpr int kTagAssign = 101;
constexpr int kTagResult = 102;      // worker -> rank 0: result bytes (and a request for more)
constexpr int kTagSideJob = 103;     // rank 0 -> worker: a side job's bytes
constexpr int kTagSideAnswer = 104;  // worker -> rank 0: its answer
constexpr int64_t kStop = -1, kSideJob = -2;

// Hands every message of `tag` waiting now to on_message(source, bytes); whether there was one.
template <typename OnMessage>
bool ReceiveWaiting(int tag, MPI_Comm comm, const OnMessage& on_message) {
  for (bool any = false;; any = true) {
    int flag = 0, count = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, tag, comm, &flag, &status);
    if (!flag) return any;
    MPI_Get_count(&status, MPI_BYTE, &count);
    std::string bytes(count, '\0');
    MPI_Recv(bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, tag, comm, MPI_STATUS_IGNORE);
    on_message(status.MPI_SOURCE, std::move(bytes));
  }
}

}  // namespace

void RunCoordinator(int64_t num_tasks, MPI_Comm comm, const WorkQueueOptions& options,
                    const ProcessFn& process, const ResultFn& on_result, const TickFn& tick,
                    const SideJobs* side) {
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

  std::vector<int> outstanding(size, 0), side_outstanding(size, 0);
  std::vector<bool> stopped(size, false);
  bool side_closed = side == nullptr;
  auto close_side = [&] {
    if (!side_closed) side->close();
    side_closed = true;
  };
  if (size == 1) close_side();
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
  auto stop = [&](int rank) {
    if (stopped[rank]) return;
    const std::array<int64_t, 2> message = {kStop, kStop};
    MPI_Send(message.data(), 2, MPI_INT64_T, rank, kTagAssign, comm);
    stopped[rank] = true;
    if (std::find(stopped.begin() + 1, stopped.end(), false) == stopped.end()) close_side();
  };
  // With side jobs a worker without tasks is kept until they settle (side->settle), so that
  // what the last results start (the last ingest's compaction) still runs on a worker.
  std::vector<bool> idle(size, false);
  auto assign = [&](int rank) {
    const std::array<int64_t, 2> range = take();
    if (range[0] < 0) {
      if (side_closed || failed()) stop(rank);
      else idle[rank] = true;
      return;
    }
    MPI_Send(range.data(), 2, MPI_INT64_T, rank, kTagAssign, comm);
    ++outstanding[rank];
  };
  for (int rank = 1; rank < size; ++rank)
    for (int k = 0; k < options.prefetch && !stopped[rank]; ++k) assign(rank);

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

  // Side jobs to the live worker with the fewest in hand (the first after the last one chosen
  // among equals), so that compactions spread over the workers.
  int last_side_rank = 0;
  auto dispatch_side = [&] {
    bool sent = false;
    while (!side_closed) {
      int best = -1;
      for (int k = 1; k < size; ++k) {
        const int r = 1 + (last_side_rank + k - 1) % (size - 1);
        if (!stopped[r] && (best < 0 || side_outstanding[r] < side_outstanding[best])) best = r;
      }
      if (best < 0) break;
      std::optional<std::string> job = side->take();
      if (!job) break;
      const std::array<int64_t, 2> header = {kSideJob, static_cast<int64_t>(job->size())};
      MPI_Send(header.data(), 2, MPI_INT64_T, best, kTagAssign, comm);
      MPI_Send(job->data(), static_cast<int>(job->size()), MPI_BYTE, best, kTagSideJob, comm);
      ++side_outstanding[best];
      last_side_rank = best;
      sent = true;
    }
    return sent;
  };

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
    busy |= ReceiveWaiting(kTagResult, comm, [&](int source, std::string result) {
      --outstanding[source];
      assign(source);  // next index first, so the worker's queue stays full
      handle(std::move(result));
    });
    busy |= ReceiveWaiting(kTagSideAnswer, comm, [&](int source, std::string answer) {
      --side_outstanding[source];
      side->done(std::move(answer));
    });
    if (dispatch_side()) busy = true;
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
      finished = outstanding[rank] == 0 && side_outstanding[rank] == 0;
    // Every task's result is in: once the side jobs settle, the kept workers are stopped.
    if (finished && std::find(idle.begin(), idle.end(), true) != idle.end()) {
      bool settled = true;
      if (!side_closed && !failed()) try {
          settled = side->settle();
        } catch (...) {
          fail(std::current_exception());
        }
      if (settled || failed())
        for (int rank = 1; rank < size; ++rank)
          if (idle[rank]) stop(rank), idle[rank] = false;
    }
    for (int rank = 1; rank < size && finished; ++rank) finished = stopped[rank];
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
  close_side();
  if (local.joinable()) local.join();
  if (error) std::rethrow_exception(error);
}

void RunWorker(MPI_Comm comm, [[maybe_unused]] const WorkQueueOptions& options,
               const ProcessFn& process, const SideJobs* side) {
  std::mutex mutex;
  std::condition_variable work_ready, side_ready, main_wake;
  std::deque<std::array<int64_t, 2>> pending;   // chunks for the task thread
  std::deque<std::string> results, answers;      // to send
  std::deque<std::string> side_jobs;             // for the side thread
  bool stopped = false, computing = false, answering = false;
  std::exception_ptr error;

  std::thread tasks([&] {
    std::unique_lock<std::mutex> lock(mutex);
    while (true) {
      work_ready.wait(lock, [&] { return !pending.empty() || stopped || error; });
      if (pending.empty() || error) break;
      const std::array<int64_t, 2> range = pending.front();
      pending.pop_front();
      computing = true;
      lock.unlock();
      std::string result;
      std::exception_ptr failure;
      try {
        result = process(range[0], range[1]);
      } catch (...) {
        failure = std::current_exception();
      }
      lock.lock();
      computing = false;
      if (failure) error = failure;
      else results.push_back(std::move(result));
      main_wake.notify_one();
    }
  });
  bool side_quit = false;
  std::thread side_thread;
  if (side)
    side_thread = std::thread([&] {
      std::unique_lock<std::mutex> lock(mutex);
      while (true) {
        side_ready.wait(lock, [&] { return !side_jobs.empty() || side_quit; });
        if (side_jobs.empty()) break;
        std::string job = std::move(side_jobs.front());
        side_jobs.pop_front();
        answering = true;
        lock.unlock();
        std::string answer = side->run(job);
        lock.lock();
        answering = false;
        answers.push_back(std::move(answer));
        main_wake.notify_one();
      }
    });

  // Sends in flight, each with its bytes.
  std::deque<std::pair<MPI_Request, std::string>> sends;
  auto send = [&](std::string bytes, int tag) {
    sends.emplace_back(MPI_REQUEST_NULL, std::move(bytes));
    auto& [request, data] = sends.back();
    MPI_Isend(data.data(), static_cast<int>(data.size()), MPI_BYTE, 0, tag, comm, &request);
  };
  std::array<int64_t, 2> incoming{};
  MPI_Request request;
  MPI_Irecv(incoming.data(), 2, MPI_INT64_T, 0, kTagAssign, comm, &request);
  bool listening = true;
  // Up to 5 ms between MPI tests while the chunk computes: a result or an answer wakes the
  // thread at once, and the next chunks are already queued (prefetch).
  IdleBackoff backoff(5000);
  while (true) {
    bool busy = false;
    while (listening) {
      int flag = 0;
      MPI_Test(&request, &flag, MPI_STATUS_IGNORE);
      if (!flag) break;
      busy = true;
      std::lock_guard<std::mutex> lock(mutex);
      if (incoming[0] == kStop) {
        stopped = true;
        listening = false;
        work_ready.notify_one();
        break;
      }
      if (incoming[0] == kSideJob) {
        std::string job(static_cast<size_t>(incoming[1]), '\0');
        MPI_Recv(job.data(), static_cast<int>(job.size()), MPI_BYTE, 0, kTagSideJob, comm,
                 MPI_STATUS_IGNORE);
        side_jobs.push_back(std::move(job));
        side_ready.notify_one();
      } else {
        pending.push_back(incoming);
        work_ready.notify_one();
      }
      MPI_Irecv(incoming.data(), 2, MPI_INT64_T, 0, kTagAssign, comm, &request);
    }
    bool finished;
    {
      std::unique_lock<std::mutex> lock(mutex);
      for (; !results.empty(); results.pop_front(), busy = true)
        send(std::move(results.front()), kTagResult);
      for (; !answers.empty(); answers.pop_front(), busy = true)
        send(std::move(answers.front()), kTagSideAnswer);
      finished = (stopped && pending.empty() && !computing && side_jobs.empty() && !answering) ||
                 error;
    }
    while (!sends.empty()) {
      int flag = 0;
      MPI_Test(&sends.front().first, &flag, MPI_STATUS_IGNORE);
      if (!flag) break;
      sends.pop_front();
    }
    if (finished && sends.empty()) break;
    if (busy) {
      backoff.Reset();
    } else {
      // Woken at once by a result or an answer; MPI is tested again when the sleep ends.
      std::unique_lock<std::mutex> lock(mutex);
      main_wake.wait_for(lock, std::chrono::microseconds(backoff.us()),
                         [&] { return !results.empty() || !answers.empty() || error; });
      backoff.Grow();
    }
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    side_quit = true;
    side_ready.notify_one();
    work_ready.notify_one();
  }
  if (side_thread.joinable()) side_thread.join();
  tasks.join();
  if (listening) MPI_Cancel(&request), MPI_Request_free(&request);
  if (error) std::rethrow_exception(error);
}

}  // namespace textile::index
