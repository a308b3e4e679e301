#include "indexer/index/remote_compaction.h"

#include <cstring>

#include <spdlog/spdlog.h>

#include "indexer/store/feature_store.h"
#include "indexer/store/sst_batch.h"

namespace textile::index {
namespace {

// A job: its id (8 bytes) and RocksDB's input. An answer: the id, 1 byte (1: done) and RocksDB's
// result or, when not done, the cause.
std::string Pack(uint64_t id, std::string_view rest, std::optional<bool> done = std::nullopt) {
  std::string out(sizeof(id), '\0');
  std::memcpy(out.data(), &id, sizeof(id));
  if (done) out.push_back(*done ? 1 : 0);
  out.append(rest);
  return out;
}

uint64_t IdOf(const std::string& bytes) {
  uint64_t id = 0;
  if (bytes.size() >= sizeof(id)) std::memcpy(&id, bytes.data(), sizeof(id));
  return id;
}

}  // namespace

SideJobs RemoteCompactions(store::CompactionQueue* queue, const std::filesystem::path& db,
                           const std::string& job_id) {
  SideJobs jobs;
  jobs.take = [queue]() -> std::optional<std::string> {
    auto job = queue->Take();
    if (!job) return std::nullopt;
    return Pack(job->id, job->input);
  };
  jobs.done = [queue](std::string answer) {
    const uint64_t id = IdOf(answer);
    const bool done = answer.size() > sizeof(id) && answer[sizeof(id)] == 1;
    std::string rest = answer.size() > sizeof(id) ? answer.substr(sizeof(id) + 1) : "";
    if (!done) {
      spdlog::warn("compaction {} failed on a worker ({}); running it on rank 0", id, rest);
      queue->Complete(id, std::nullopt);
    } else {
      queue->Complete(id, std::move(rest));
    }
  };
  jobs.close = [queue] { queue->Close(); };
  jobs.run = [db, job_id](const std::string& job) {
    const uint64_t id = IdOf(job);
    try {
      const std::filesystem::path out =
          store::StagingDir(db) / ("compaction-" + job_id + "-" + std::to_string(id));
      return Pack(id, store::RunCompaction(db, out, job.substr(sizeof(id))), true);
    } catch (const std::exception& e) {
      return Pack(id, e.what(), false);
    }
  };
  return jobs;
}

}  // namespace textile::index
