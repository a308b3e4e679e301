#include "indexer/store/compaction_queue.h"

#include <rocksdb/db.h>

#include "indexer/store/store_error.h"
#include "indexer/store/rocksdb_options.h"
#include "indexer/store/schema.h"

namespace textile::store {

using rocksdb::CompactionServiceJobStatus;

CompactionServiceJobStatus CompactionQueue::StartV2(const rocksdb::CompactionServiceJobInfo& info,
                                                    const std::string& input) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) {
    ++local_;
    return CompactionServiceJobStatus::kUseLocal;
  }
  jobs_[info.job_id] = State{};
  waiting_.push_back({info.job_id, input});
  changed_.notify_all();
  return CompactionServiceJobStatus::kSuccess;
}

CompactionServiceJobStatus CompactionQueue::WaitForCompleteV2(
    const rocksdb::CompactionServiceJobInfo& info, std::string* result) {
  std::unique_lock<std::mutex> lock(mutex_);
  auto it = jobs_.find(info.job_id);
  if (it == jobs_.end()) return CompactionServiceJobStatus::kUseLocal;
  State& job = it->second;
  changed_.wait(lock, [&] { return job.done || (closed_ && !job.taken); });
  std::optional<std::string> answer = std::move(job.result);
  jobs_.erase(it);
  if (!answer) {
    ++local_;
    return CompactionServiceJobStatus::kUseLocal;
  }
  ++remote_;
  *result = std::move(*answer);
  return CompactionServiceJobStatus::kSuccess;
}

std::optional<CompactionQueue::Job> CompactionQueue::Take() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_ || waiting_.empty()) return std::nullopt;
  Job job = std::move(waiting_.front());
  waiting_.pop_front();
  jobs_[job.id].taken = true;
  return job;
}

void CompactionQueue::Complete(uint64_t id, std::optional<std::string> result) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = jobs_.find(id);
  if (it == jobs_.end() || !it->second.taken) return;
  it->second.done = true;
  it->second.result = std::move(result);
  changed_.notify_all();
}

void CompactionQueue::Close() {
  std::lock_guard<std::mutex> lock(mutex_);
  closed_ = true;
  waiting_.clear();  // their waiters see closed_ && !taken
  changed_.notify_all();
}

int64_t CompactionQueue::remote() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return remote_;
}

int64_t CompactionQueue::local() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return local_;
}

std::string RunCompaction(const std::filesystem::path& db, const std::filesystem::path& output_dir,
                          const std::string& input) {
  std::error_code ec;
  std::filesystem::create_directories(output_dir, ec);
  if (ec) throw StoreError("cannot create " + output_dir.string() + ": " + ec.message());
  // What OpenAndCompact cannot read from the store's OPTIONS file. Every column family has the
  // same table format (StoreColumnFamilyOptions sets none), so one factory serves them all.
  rocksdb::CompactionServiceOptionsOverride override;
  override.table_factory = StoreColumnFamilyOptions(kFeaturesCf).table_factory;
  std::string result;
  const rocksdb::Status status =
      rocksdb::DB::OpenAndCompact(db.string(), output_dir.string(), input, &result, override);
  if (!status.ok())
    throw StoreError("compaction of feature store " + db.string() + " into " +
                     output_dir.string() + ": " + status.ToString());
  return result;
}

}  // namespace textile::store
