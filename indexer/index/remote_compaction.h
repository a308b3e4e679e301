#pragma once

#include <filesystem>
#include <string>

#include "indexer/index/work_queue.h"
#include "indexer/store/compaction_queue.h"

namespace textile::index {

// The store's compactions as the work queue's side jobs: rank 0's CompactionQueue hands each to a
// worker, which runs it on the store read only (store::RunCompaction, output under the store's
// staging directory) and answers with RocksDB's result; rank 0's RocksDB thread then moves the
// output in. A compaction that fails on the worker is logged and runs on rank 0 instead.
// `queue` is rank 0's (nullptr on the workers); `job_id` names the output directories.
SideJobs RemoteCompactions(store::CompactionQueue* queue, const std::filesystem::path& db,
                           const std::string& job_id);

}  // namespace textile::index
