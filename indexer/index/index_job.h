#pragma once

#include <filesystem>
#include <string>

#include <mpi.h>

#include "indexer/index/sample_indexer.h"

namespace textile::index {

struct JobOptions {
  std::filesystem::path manifest;
  std::filesystem::path db;
  std::filesystem::path root;       // empty: the manifest's directory
  std::filesystem::path summary;    // empty: stdout only
  bool allow_outside_root = false;
  bool prune = false;
  bool sync = false;
  std::string coordinator_works = "auto";  // auto: rank 0 also indexes when there are <= 4 ranks
  int prefetch = 2;
  // How records reach the store (docs/indexing.md, "Write paths"): "batch" — each
  // sample's records travel to rank 0, which commits one WriteBatch per sample; "sst" — every
  // indexing rank writes its samples into SST files under the store's staging directory and
  // rank 0 ingests them, a batch at a time; "auto" — ChooseWritePath.
  std::string write_path = "auto";
  int64_t chunk = 64;                    // sst: most samples per work message (and per batch)
  // sst: a rank writes its batch once it holds this much (a chunk of 64 samples of 256 x 256 with
  // float maps is ~150 MB: one ingest per chunk, what the ceiling measurement ran with)
  uint64_t batch_bytes = 256ull << 20;
  // sst with worker ranks: "workers" — the store's compactions run on the workers
  // (remote_compaction.h), so that rank 0 only coordinates and ingests; "writer" — RocksDB runs
  // them on rank 0 as it would alone.
  std::string compactions = "workers";
  double progress_interval_s = 1.0;
  IndexOptions index;

  // Throws std::invalid_argument naming the first bad field (textile-index calls it before
  // MPI_Init; RunIndexJob's callers should too).
  void Check() const;
};

// Exit codes of textile-index.
inline constexpr int kExitOk = 0;
inline constexpr int kExitSampleFailures = 1;  // the job finished; some samples failed
inline constexpr int kExitFatal = 2;           // bad arguments, unreadable manifest, store refused

enum class WritePath { kBatch, kSst };
// "batch" or "sst" as asked; "auto": the measured choice for a catalogue of this many entries.
WritePath ChooseWritePath(const std::string& asked, int64_t entries);

// The whole batch job, collective over comm: rank 0 coordinates, writes the store, prints
// progress and the summary; every rank indexes. Returns the exit code (the same on every rank).
int RunIndexJob(const JobOptions& options, MPI_Comm comm);

}  // namespace textile::index
