#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include <rocksdb/options.h>

namespace textile::store {

// The store's compactions run by another process: RocksDB's remote compaction (a
// rocksdb::CompactionService; DB::OpenAndCompact on the other side). textile-index gives them to
// its worker ranks so that the writer rank only coordinates and ingests: the features column
// family's compaction was most of the writer's CPU per sample on the SST path (docs/indexing.md,
// "Write paths"). A RocksDB background thread that starts a compaction waits in WaitForCompleteV2
// until Complete() brings the other side's result; a job that fails there, or that nobody took
// before Close(), runs here as a local compaction would have (kUseLocal), so the store never
// depends on a worker staying alive.
class CompactionQueue : public rocksdb::CompactionService {
 public:
  struct Job {
    uint64_t id = 0;
    std::string input;  // CompactionServiceInput, for RunCompaction
  };

  const char* Name() const override { return "TextileCompactionQueue"; }
  rocksdb::CompactionServiceJobStatus StartV2(const rocksdb::CompactionServiceJobInfo& info,
                                              const std::string& input) override;
  rocksdb::CompactionServiceJobStatus WaitForCompleteV2(
      const rocksdb::CompactionServiceJobInfo& info, std::string* result) override;

  // The next job nobody has taken yet.
  std::optional<Job> Take();
  // A taken job's result; nullopt: it failed over there and runs here.
  void Complete(uint64_t id, std::optional<std::string> result);
  // From now on every job runs here: those not taken yet and those started later.
  void Close();

  int64_t remote() const;  // jobs completed by another process
  int64_t local() const;   // jobs that ran here instead

 private:
  struct State {
    bool taken = false, done = false;
    std::optional<std::string> result;
  };
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> waiting_;
  std::map<uint64_t, State> jobs_;
  bool closed_ = false;
  int64_t remote_ = 0, local_ = 0;
};

// The other side: runs the compaction `input` describes on the store `db` (read only: the output
// goes to `output_dir`, which the store's writer then moves in) and returns its result for
// CompactionQueue::Complete. Throws StoreError with RocksDB's cause.
std::string RunCompaction(const std::filesystem::path& db, const std::filesystem::path& output_dir,
                          const std::string& input);

}  // namespace textile::store
