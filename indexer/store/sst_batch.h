#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "indexer/store/sample_records.h"

namespace textile::store {

// Several samples' records as one SST file per column family, written by any rank with
// rocksdb::SstFileWriter and moved into the store by the rank that holds it in one atomic
// IngestExternalFiles (FeatureStore::Ingest): how textile-index's worker ranks write without
// sending their records through rank 0 (docs/indexing.md, "Write paths").
struct SstBatch {
  struct File {
    std::string cf;
    std::string path;
  };
  // A sample that replaces a version stored before the job: its new keys, from which the
  // writer finds the old version's keys that the new one no longer has (FeatureStore::Ingest).
  struct Replaced {
    std::string id;
    std::vector<std::string> map_keys, feature_keys;
  };
  std::vector<File> files;
  std::vector<std::string> sample_ids;  // in the order they were added
  std::vector<Replaced> replaced;
  uint64_t bytes = 0;  // of the files

  bool empty() const { return sample_ids.empty(); }
  std::string Serialize() const;
  static SstBatch Parse(std::string_view bytes);  // throws std::runtime_error if malformed
};

// Where a store's batches wait for ingestion: `db`/staging (same file system, so the ingest is a
// rename). Whatever a killed job left there is deleted by the next job's writer rank.
std::filesystem::path StagingDir(const std::filesystem::path& db);

// Collects samples and writes them as one SstBatch. Keys are sorted when the batch is written
// (SstFileWriter takes them in order), so records can be added in any order.
class SstBatchWriter {
 public:
  // Files go to `dir` (created if missing), named `prefix`-NNNNNN-CF.sst.
  SstBatchWriter(std::filesystem::path dir, std::string prefix);
  ~SstBatchWriter();
  SstBatchWriter(const SstBatchWriter&) = delete;
  SstBatchWriter& operator=(const SstBatchWriter&) = delete;

  // `replaces`: the store held a version of this sample when the job started.
  void Add(SampleRecords records, bool replaces);
  size_t samples() const { return ids_.size(); }
  uint64_t bytes() const { return bytes_; }  // keys and values pending
  // Writes what was added since the last call (an empty batch when nothing was), after dropping
  // the previous batch's maps file from the page cache (sst_batch.cc: why). Throws StoreError
  // naming the file on an I/O error.
  SstBatch Finish();

 private:
  using Rows = std::vector<std::pair<std::string, std::string>>;
  std::filesystem::path dir_;
  std::string prefix_;
  int64_t sequence_ = 0;
  Rows samples_, maps_, features_;
  std::vector<std::string> ids_;
  std::vector<SstBatch::Replaced> replaced_;
  uint64_t bytes_ = 0;
  int previous_maps_fd_ = -1;  // the last batch's maps file, read only, -1 if none
};

}  // namespace textile::store
