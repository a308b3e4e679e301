#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include <mpi.h>

namespace textile::index {

// Dynamic work distribution over MPI: rank 0 is the coordinator and hands out task indices on
// request; every result a worker sends is its request for the next index. Chosen over a shared
// MPI_Fetch_and_op counter because results must reach rank 0 anyway (it is the only rank that may
// open the RocksDB store), so the counter rides on those messages for free, and because passive-
// target one-sided progress is not guaranteed over TCP in Open MPI while rank 0 computes.
// Each worker keeps `prefetch` chunks queued so it never waits for rank 0 between samples.
// With few ranks rank 0 also works, on a second thread that takes chunks from the same counter;
// only rank 0's main thread calls MPI (MPI_THREAD_FUNNELED).
// Nobody spins while waiting (idle_wait.h): the coordinator sleeps on a condition variable that
// the local share signals, testing for MPI messages between sleeps of 50 us to 5 ms; a worker's
// main thread sleeps the same way on a condition variable its task and side threads signal.
// A chunk is a range of consecutive tasks, guided self-scheduling (Polychronopoulos & Kuck
// 1987): a quarter of the remaining tasks' share per worker, at most `max_chunk`, so the first
// chunks are large (few messages) and the last ones `min_chunk` tasks (balance at the end).
struct WorkQueueOptions {
  int prefetch = 2;
  bool coordinator_works = true;
  int64_t max_chunk = 1;
  int64_t min_chunk = 1;  // at most max_chunk
};

// Runs tasks [begin, end) and returns one result message for them all.
using ProcessFn = std::function<std::string(int64_t begin, int64_t end)>;
using ResultFn = std::function<void(std::string result)>;      // rank 0, main thread only
using TickFn = std::function<void()>;                          // rank 0, between messages

// Jobs besides the tasks, which rank 0 hands to its workers: the store's compactions
// (store::CompactionQueue via remote_compaction.h), so that rank 0's core keeps to coordinating
// (docs/indexing.md, "Write paths"). Rank 0's main thread polls `take` and sends each job to the
// live worker with the fewest in hand; the worker runs it on a thread of its own beside its
// indexing and sends back run(job), which rank 0 gives to `done`. `close` is called once no
// worker can take more (the last was told to stop, or there is none): what waits is rank 0's.
struct SideJobs {
  std::function<std::optional<std::string>()> take;      // rank 0, main thread
  std::function<void(std::string answer)> done;          // rank 0, main thread
  std::function<void()> close;                           // rank 0, main thread
  // Rank 0, once every task's result is in, until it returns true: whether no more side jobs
  // will come (the workers are kept until then).
  std::function<bool()> settle;
  std::function<std::string(const std::string&)> run;    // worker; answers, never throws
};

// Rank 0. Returns when every task's result has been handed to on_result. If on_result, tick or
// process throws, no further index is handed out, the results in flight are received and dropped,
// every worker is stopped, and the exception is rethrown here (the workers return normally).
void RunCoordinator(int64_t num_tasks, MPI_Comm comm, const WorkQueueOptions& options,
                    const ProcessFn& process, const ResultFn& on_result, const TickFn& tick,
                    const SideJobs* side = nullptr);

// Every other rank. Returns when rank 0 has no more work for it and its side jobs are answered.
// The tasks run on a thread of their own, so that the main thread (the only one that calls MPI)
// sends each result and takes side jobs while the next chunk computes.
void RunWorker(MPI_Comm comm, const WorkQueueOptions& options, const ProcessFn& process,
               const SideJobs* side = nullptr);

}  // namespace textile::index
