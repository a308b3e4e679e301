#include "indexer/index/remote_compaction.h"

#include <cstring>

#include <spdlog/spdlog.h>

#include "indexer/store/feature_store.h"
#include "indexer/store/sst_batch.h"

namespace textile::index {
namespace {

// A job: its id (8 bytes), then RocksDB's input. An answer: the id, 1 byte (1: done), then
// RocksDB's result or, when not done, the cause.
std::string IdBytes(uint64_t id) {
  std::string out(sizeof(id), '\0');
  std::memcpy(out.data(), &id, sizeof(id));
  return out;
}

uint64_t IdOf(const std::string& bytes) {
  uint64_t id = 0;
  if (bytes.size() >= sizeof(id)) std::memcpy(&id, bytes.data(), sizeof(id));
  return id;
}

std::string Answer(uint64_t id, bool done, std::string_view rest) {
  return IdBytes(id) + char(done ? 1 : 0) + std::string(rest);
}

}  // namespace

SideJobs RemoteCompactions(store::CompactionQueue* queue, const std::filesystem::path& db,
                           const std::string& job_id) {
  SideJobs jobs;
  jobs.take = [queue]() -> std::optional<std::string> {
    auto job = queue->Take();
    if (!job) return std::nullopt;
    return IdBytes(job->id) + job->input;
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
      return Answer(id, true, store::RunCompaction(db, out, job.substr(sizeof(id))));
    } catch (const std::exception& e) {
      return Answer(id, false, e.what());
    }
  };
  return jobs;
}

}  // namespace textile::index
