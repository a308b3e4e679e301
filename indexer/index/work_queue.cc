#include "indexer/index/work_queue.h"

#include "indexer/index/idle_wait.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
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

// Rank 0's side of one RunCoordinator call: the hand-out of index ranges, what each worker has
// in hand, the side jobs and rank 0's own share on a thread that never calls MPI.
class Coordinator {
 public:
  Coordinator(int64_t num_tasks, MPI_Comm comm, const WorkQueueOptions& options,
              const ProcessFn& process, const ResultFn& on_result, const TickFn& tick,
              const SideJobs* side)
      : num_tasks_(num_tasks), comm_(comm), options_(options), process_(process),
        on_result_(on_result), tick_(tick), side_(side), size_(CommSize(comm)),
        local_works_(options.coordinator_works || size_ == 1),
        workers_(std::max(1, size_ - 1 + (local_works_ ? 1 : 0))), outstanding_(size_, 0),
        side_outstanding_(size_, 0), stopped_(size_, false), idle_(size_, false),
        side_closed_(side == nullptr), local_done_(!local_works_) {}

  void Run() {
    if (size_ == 1) CloseSide();
    for (int rank = 1; rank < size_; ++rank)
      for (int k = 0; k < options_.prefetch && !stopped_[rank]; ++k) Assign(rank);
    StartLocalShare();
    // Up to 5 ms between looks for MPI messages when idle: each wake-up costs rank 0 a few us
    // of CPU (measured: 1,000 a second were ~10 % of its CPU per sample in the ceiling
    // simulation), and each worker has `prefetch` chunks queued, so a late look does not
    // starve it.
    IdleBackoff backoff(5000);
    while (true) {
      const bool busy = Exchange();
      if (Finished()) break;
      if (busy) backoff.Reset();
      else WaitForLocal(&backoff);
    }
    CloseSide();
    if (local_.joinable()) local_.join();
    if (error_) std::rethrow_exception(error_);
  }

 private:
  static int CommSize(MPI_Comm comm) {
    int size = 1;
    MPI_Comm_size(comm, &size);
    return size;
  }

  // The next chunk of indices (guided: a quarter of the rest per worker, within the options'
  // bounds), or {-1, -1} when none is left.
  std::array<int64_t, 2> Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (next_ >= num_tasks_) return {-1, -1};
    const int64_t guided = (num_tasks_ - next_ + 4 * workers_ - 1) / (4 * workers_);
    const int64_t most = std::max<int64_t>(1, options_.max_chunk);
    const int64_t chunk =
        std::clamp<int64_t>(guided, std::clamp<int64_t>(options_.min_chunk, 1, most), most);
    const std::array<int64_t, 2> range = {next_, std::min(num_tasks_, next_ + chunk)};
    next_ = range[1];
    return range;
  }

  void CloseSide() {
    if (!side_closed_) side_->close();
    side_closed_ = true;
  }

  // The first exception of on_result, tick or the local share. It stops the hand-out (no index
  // is taken any more, so every worker is told to stop on its next result), the results still
  // in flight are received and dropped, the local thread is joined, and then it is rethrown:
  // the MPI traffic ends consistent and no joinable thread is destroyed.
  void Fail(std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = e;
    next_ = num_tasks_;
  }

  bool Failed() {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_ != nullptr;
  }

  void Stop(int rank) {
    if (stopped_[rank]) return;
    const std::array<int64_t, 2> message = {kStop, kStop};
    MPI_Send(message.data(), 2, MPI_INT64_T, rank, kTagAssign, comm_);
    stopped_[rank] = true;
    if (std::find(stopped_.begin() + 1, stopped_.end(), false) == stopped_.end()) CloseSide();
  }

  // With side jobs a worker without tasks is kept until they settle (side->settle), so that
  // what the last results start (the last ingest's compaction) still runs on a worker.
  void Assign(int rank) {
    const std::array<int64_t, 2> range = Take();
    if (range[0] < 0) {
      if (side_closed_ || Failed()) Stop(rank);
      else idle_[rank] = true;
      return;
    }
    MPI_Send(range.data(), 2, MPI_INT64_T, rank, kTagAssign, comm_);
    ++outstanding_[rank];
  }

  void Handle(std::string result) {
    if (Failed()) return;
    try {
      on_result_(std::move(result));
    } catch (...) {
      Fail(std::current_exception());
    }
  }

  // Rank 0's own share, on a thread that never calls MPI.
  void StartLocalShare() {
    if (local_done_) return;
    local_ = std::thread([this] {
      try {
        for (auto range = Take(); range[0] >= 0; range = Take()) {
          std::string result = process_(range[0], range[1]);
          std::lock_guard<std::mutex> lock(mutex_);
          local_results_.push_back(std::move(result));
          local_ready_.notify_one();
        }
      } catch (...) {
        Fail(std::current_exception());
      }
      std::lock_guard<std::mutex> lock(mutex_);
      local_done_ = true;
      local_ready_.notify_one();
    });
  }

  // Side jobs to the live worker with the fewest in hand (the first after the last one chosen
  // among equals), so that compactions spread over the workers.
  bool DispatchSide() {
    bool sent = false;
    while (!side_closed_) {
      int best = -1;
      for (int k = 1; k < size_; ++k) {
        const int r = 1 + (last_side_rank_ + k - 1) % (size_ - 1);
        if (!stopped_[r] && (best < 0 || side_outstanding_[r] < side_outstanding_[best])) best = r;
      }
      if (best < 0) break;
      std::optional<std::string> job = side_->take();
      if (!job) break;
      const std::array<int64_t, 2> header = {kSideJob, static_cast<int64_t>(job->size())};
      MPI_Send(header.data(), 2, MPI_INT64_T, best, kTagAssign, comm_);
      MPI_Send(job->data(), static_cast<int>(job->size()), MPI_BYTE, best, kTagSideJob, comm_);
      ++side_outstanding_[best];
      last_side_rank_ = best;
      sent = true;
    }
    return sent;
  }

  // The local results, the workers' results and side answers waiting now, the side jobs ready
  // and a tick; whether any message moved.
  bool Exchange() {
    bool busy = false;
    for (;;) {
      std::string result;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (local_results_.empty()) break;
        result = std::move(local_results_.front());
        local_results_.pop_front();
      }
      Handle(std::move(result));
      busy = true;
    }
    busy |= ReceiveWaiting(kTagResult, comm_, [&](int source, std::string result) {
      --outstanding_[source];
      Assign(source);  // next index first, so the worker's queue stays full
      Handle(std::move(result));
    });
    busy |= ReceiveWaiting(kTagSideAnswer, comm_, [&](int source, std::string answer) {
      --side_outstanding_[source];
      side_->done(std::move(answer));
    });
    if (DispatchSide()) busy = true;
    if (!Failed()) {
      try {
        tick_();
      } catch (...) {
        Fail(std::current_exception());
      }
    }
    return busy;
  }

  // Every task's result is in and every worker stopped. Once the results are in, the kept
  // workers are stopped when the side jobs settle.
  bool Finished() {
    bool finished;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      finished = local_done_ && local_results_.empty();
    }
    for (int rank = 1; rank < size_ && finished; ++rank)
      finished = outstanding_[rank] == 0 && side_outstanding_[rank] == 0;
    if (finished && std::find(idle_.begin(), idle_.end(), true) != idle_.end()) {
      bool settled = true;
      if (!side_closed_ && !Failed()) try {
          settled = side_->settle();
        } catch (...) {
          Fail(std::current_exception());
        }
      if (settled || Failed())
        for (int rank = 1; rank < size_; ++rank)
          if (idle_[rank]) Stop(rank), idle_[rank] = false;
    }
    for (int rank = 1; rank < size_ && finished; ++rank) finished = stopped_[rank];
    return finished;
  }

  // Woken at once by a local result; MPI messages are looked for when the sleep ends.
  void WaitForLocal(IdleBackoff* backoff) {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool was_done = local_done_;
    local_ready_.wait_for(lock, std::chrono::microseconds(backoff->us()),
                          [&] { return !local_results_.empty() || local_done_ != was_done; });
    backoff->Grow();
  }

  const int64_t num_tasks_;
  const MPI_Comm comm_;
  const WorkQueueOptions& options_;
  const ProcessFn& process_;
  const ResultFn& on_result_;
  const TickFn& tick_;
  const SideJobs* const side_;
  const int size_;
  const bool local_works_;
  const int64_t workers_;

  std::mutex mutex_;  // guards next_, error_ and the local share's results
  int64_t next_ = 0;
  std::exception_ptr error_;
  std::vector<int> outstanding_, side_outstanding_;
  std::vector<bool> stopped_, idle_;
  bool side_closed_;
  int last_side_rank_ = 0;
  std::deque<std::string> local_results_;
  std::condition_variable local_ready_;  // a local result (or the local share's end)
  bool local_done_;
  std::thread local_;
};

// A worker rank's side of one RunWorker call: its main thread talks MPI with rank 0, a task
// thread computes the chunks and a side thread runs the side jobs.
class Worker {
 public:
  Worker(MPI_Comm comm, const ProcessFn& process, const SideJobs* side)
      : comm_(comm), process_(process), side_(side) {}

  void Run() {
    tasks_ = std::thread([this] { ComputeChunks(); });
    if (side_) side_thread_ = std::thread([this] { RunSideJobs(); });
    MPI_Irecv(incoming_.data(), 2, MPI_INT64_T, 0, kTagAssign, comm_, &request_);
    // Up to 5 ms between MPI tests while the chunk computes: a result or an answer wakes the
    // thread at once, and the next chunks are already queued (prefetch).
    IdleBackoff backoff(5000);
    while (true) {
      bool busy = ReceiveAssignments();
      const bool finished = SendOutput(&busy);
      CompleteSends();
      if (finished && sends_.empty()) break;
      if (busy) backoff.Reset();
      else WaitForOutput(&backoff);
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      side_quit_ = true;
      side_ready_.notify_one();
      work_ready_.notify_one();
    }
    if (side_thread_.joinable()) side_thread_.join();
    tasks_.join();
    if (listening_) MPI_Cancel(&request_), MPI_Request_free(&request_);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  // The task thread: the queued chunks one at a time, until stopped with none left or failed.
  void ComputeChunks() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      work_ready_.wait(lock, [&] { return !pending_.empty() || stopped_ || error_; });
      if (pending_.empty() || error_) break;
      const std::array<int64_t, 2> range = pending_.front();
      pending_.pop_front();
      computing_ = true;
      lock.unlock();
      std::string result;
      std::exception_ptr failure;
      try {
        result = process_(range[0], range[1]);
      } catch (...) {
        failure = std::current_exception();
      }
      lock.lock();
      computing_ = false;
      if (failure) error_ = failure;
      else results_.push_back(std::move(result));
      main_wake_.notify_one();
    }
  }

  // The side thread: the side jobs in arrival order, until told to quit with none left.
  void RunSideJobs() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      side_ready_.wait(lock, [&] { return !side_jobs_.empty() || side_quit_; });
      if (side_jobs_.empty()) break;
      std::string job = std::move(side_jobs_.front());
      side_jobs_.pop_front();
      answering_ = true;
      lock.unlock();
      std::string answer = side_->run(job);
      lock.lock();
      answering_ = false;
      answers_.push_back(std::move(answer));
      main_wake_.notify_one();
    }
  }

  // Every assignment arrived: a chunk to the task thread, a side job to the side thread, or the
  // stop; whether there was one.
  bool ReceiveAssignments() {
    bool busy = false;
    while (listening_) {
      int flag = 0;
      MPI_Test(&request_, &flag, MPI_STATUS_IGNORE);
      if (!flag) break;
      busy = true;
      std::lock_guard<std::mutex> lock(mutex_);
      if (incoming_[0] == kStop) {
        stopped_ = true;
        listening_ = false;
        work_ready_.notify_one();
        break;
      }
      if (incoming_[0] == kSideJob) {
        std::string job(static_cast<size_t>(incoming_[1]), '\0');
        MPI_Recv(job.data(), static_cast<int>(job.size()), MPI_BYTE, 0, kTagSideJob, comm_,
                 MPI_STATUS_IGNORE);
        side_jobs_.push_back(std::move(job));
        side_ready_.notify_one();
      } else {
        pending_.push_back(incoming_);
        work_ready_.notify_one();
      }
      MPI_Irecv(incoming_.data(), 2, MPI_INT64_T, 0, kTagAssign, comm_, &request_);
    }
    return busy;
  }

  // The results and answers ready, sent (`busy` set when any); whether the worker is done:
  // stopped with nothing queued or running, or failed.
  bool SendOutput(bool* busy) {
    std::unique_lock<std::mutex> lock(mutex_);
    for (; !results_.empty(); results_.pop_front(), *busy = true)
      Send(std::move(results_.front()), kTagResult);
    for (; !answers_.empty(); answers_.pop_front(), *busy = true)
      Send(std::move(answers_.front()), kTagSideAnswer);
    return (stopped_ && pending_.empty() && !computing_ && side_jobs_.empty() && !answering_) ||
           error_;
  }

  void Send(std::string bytes, int tag) {
    sends_.emplace_back(MPI_REQUEST_NULL, std::move(bytes));
    auto& [request, data] = sends_.back();
    MPI_Isend(data.data(), static_cast<int>(data.size()), MPI_BYTE, 0, tag, comm_, &request);
  }

  // Drops the sends that completed, oldest first.
  void CompleteSends() {
    while (!sends_.empty()) {
      int flag = 0;
      MPI_Test(&sends_.front().first, &flag, MPI_STATUS_IGNORE);
      if (!flag) break;
      sends_.pop_front();
    }
  }

  // Woken at once by a result or an answer; MPI is tested again when the sleep ends.
  void WaitForOutput(IdleBackoff* backoff) {
    std::unique_lock<std::mutex> lock(mutex_);
    main_wake_.wait_for(lock, std::chrono::microseconds(backoff->us()),
                        [&] { return !results_.empty() || !answers_.empty() || error_; });
    backoff->Grow();
  }

  const MPI_Comm comm_;
  const ProcessFn& process_;
  const SideJobs* const side_;

  std::mutex mutex_;
  std::condition_variable work_ready_, side_ready_, main_wake_;
  std::deque<std::array<int64_t, 2>> pending_;  // chunks for the task thread
  std::deque<std::string> results_, answers_;    // to send
  std::deque<std::string> side_jobs_;            // for the side thread
  bool stopped_ = false, computing_ = false, answering_ = false, side_quit_ = false;
  std::exception_ptr error_;
  std::thread tasks_, side_thread_;

  // Main thread only: the sends in flight, each with its bytes, and the assignment awaited.
  std::deque<std::pair<MPI_Request, std::string>> sends_;
  std::array<int64_t, 2> incoming_{};
  MPI_Request request_;
  bool listening_ = true;
};

}  // namespace

void RunCoordinator(int64_t num_tasks, MPI_Comm comm, const WorkQueueOptions& options,
                    const ProcessFn& process, const ResultFn& on_result, const TickFn& tick,
                    const SideJobs* side) {
  Coordinator(num_tasks, comm, options, process, on_result, tick, side).Run();
}

void RunWorker(MPI_Comm comm, [[maybe_unused]] const WorkQueueOptions& options,
               const ProcessFn& process, const SideJobs* side) {
  Worker(comm, process, side).Run();
}

}  // namespace textile::index
