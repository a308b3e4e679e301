#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "indexer/store/sample_records.h"
#include "indexer/store/store_error.h"
#include "proto/textile.pb.h"

namespace rocksdb {
class DB;
class ColumnFamilyHandle;
class CompactionService;
class Status;
}  // namespace rocksdb

namespace textile::store {

struct SstBatch;

struct StoreOptions {
  bool create_if_missing = true;
  // No LOCK taken, so a query or render service can read while an indexer writes (it sees the
  // state at open time). Writes throw.
  bool read_only = false;
  // fsync the WAL on each commit. Off: a killed process loses nothing (the WAL is in the page
  // cache); only a power cut can drop the last commits, which a rerun then redoes.
  bool sync = false;
  // Non-empty: open as a RocksDB secondary instance keeping its own files in this directory (no
  // LOCK; several may follow one writer). It sees the store as of the last TryCatchUpWithPrimary.
  std::filesystem::path secondary_dir;
  // Set: the store's compactions are handed to it (CompactionQueue: textile-index's workers run
  // them); RocksDB runs them itself otherwise.
  std::shared_ptr<rocksdb::CompactionService> compaction_service;
};

// A per-sample error as recorded in the errors column family (JSON value).
struct ErrorRecord {
  std::string key;    // SampleErrorKey(id) or ManifestErrorKey(line)
  std::string sample; // may be empty for a manifest line without an id
  std::string stage;  // "manifest" | "read" | "solve" | "integrate" | "features" | "store"
  std::string cause;
  int64_t unix_ms = 0;
  std::string job;
};

// An errors column family value (JSON) as an ErrorRecord; a value that is not a JSON object of
// the expected fields (a unix_ms that is not a whole number in int64's range included) becomes
// the cause, verbatim. Never throws.
ErrorRecord DecodeErrorRecord(const std::string& key, const std::string& value);

// The "state" of a jobs column family record ("running", "interrupted", "complete"), or "" when
// the record is not a JSON object with a string state. Never throws.
std::string JobState(const std::string& record);

// The feature store (schema.h): one RocksDB database shared by the indexer, the query service and
// the render service. RocksDB lets one process open a database for writing at a time, so in an
// MPI job only the writer rank holds a FeatureStore.
class FeatureStore {
  static constexpr int kSchemaVersionUnknown = 0;

 public:
  static std::unique_ptr<FeatureStore> Open(const std::filesystem::path& dir,
                                            const StoreOptions& options = {});
  ~FeatureStore();
  FeatureStore(const FeatureStore&) = delete;
  FeatureStore& operator=(const FeatureStore&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  // The schema version of the store as open (schema.h), and the version it had before this
  // writer upgraded it (0: not upgraded).
  int schema_version() const { return version_; }
  int upgraded_from() const { return upgraded_from_; }

  // Writes every record of one sample atomically (one WriteBatch): removes the keys its previous
  // version owned and the new one does not, and clears its error record. Fills meta.map_keys and
  // meta.feature_keys from the records.
  void Commit(SampleRecords records);

  // Moves the files of a batch written by SstBatchWriter (on any rank) into the store in one
  // atomic IngestExternalFiles: every sample of the batch appears whole, or none does. Keys a
  // replaced sample's old version owned and its new one lacks are deleted first (its old meta
  // kept whole, without its hash, until the ingest lands), and the error records of
  // `clear_errors` with them.
  void Ingest(const SstBatch& batch, const std::vector<std::string>& clear_errors = {});
  // Several batches in one IngestExternalFiles, all or none (one MANIFEST write and one memtable
  // check for all: textile-index ingests what its ranks wrote in the last 0.5 s together).
  void Ingest(const std::vector<SstBatch>& batches, const std::vector<std::string>& clear_errors);

  // Removes a sample's records from every column family (also atomically).
  void DeleteSample(const std::string& id);

  std::optional<proto::SampleMeta> GetSample(const std::string& id) const;
  std::vector<proto::SampleMeta> ListSamples() const;
  // id -> content hash of every indexed sample (what a resumed job compares against).
  std::map<std::string, std::string> SampleHashes() const;
  std::optional<proto::Map> GetMap(const std::string& id, const std::string& kind) const;
  // One (method, data) table by a prefix scan, in sample id order.
  std::vector<proto::FeatureVector> LoadFeatures(const std::string& method,
                                                 const std::string& data) const;
  // The (method, data) tables present, in key order; one Seek per table, not a full scan.
  std::vector<std::pair<std::string, std::string>> ListFeatureTables() const;
  // Streams one (method, data) table in sample id order without holding it all (one message
  // reused); the sample CF likewise.
  // Only ids in [from_id, to_id) when given (empty to_id: to the table's end), so several
  // threads can read one table.
  void ForEachFeature(const std::string& method, const std::string& data,
                      const std::function<void(const proto::FeatureVector&)>& fn,
                      std::string_view from_id = {}, std::string_view to_id = {}) const;
  // The same records undecoded: the key "method/data/id" and the serialised FeatureVector
  // (views valid during the call), for a reader that decodes only what it needs.
  void ForEachFeatureRecord(
      const std::string& method, const std::string& data,
      const std::function<void(std::string_view key, std::string_view value)>& fn,
      std::string_view from_id = {}, std::string_view to_id = {}) const;
  void ForEachSample(const std::function<void(const proto::SampleMeta&)>& fn) const;
  std::optional<proto::FeatureVector> GetFeature(const std::string& method, const std::string& data,
                                                 const std::string& id) const;

  void PutError(const ErrorRecord& error);
  void DeleteErrorsWithPrefix(const std::string& prefix);
  std::vector<ErrorRecord> ListErrors() const;

  void PutJob(const std::string& id, const std::string& json);
  std::optional<std::string> GetJob(const std::string& id) const;

  // The catalogue's settings (the default column family, beside the schema record; keys in
  // schema.h, e.g. kRankingKey): small values a reader follows on catch-up.
  void PutSetting(const std::string& key, const std::string& value);
  void DeleteSetting(const std::string& key);
  std::optional<std::string> GetSetting(const std::string& key) const;

  // Raw key/value pairs of one column family, in key order (tests, tools).
  std::vector<std::pair<std::string, std::string>> Scan(std::string_view cf) const;
  // The same one record at a time, without holding a whole column family (textile-store).
  void ForEach(std::string_view cf,
               const std::function<void(std::string_view key, std::string_view value)>& fn) const;
  // One raw value, or nullopt when the key is absent.
  std::optional<std::string> GetRaw(std::string_view cf, const std::string& key) const;
  // Total size of the database's files on disk.
  uint64_t DiskBytes() const;
  // Bytes of one column family's SST files (its compressed size once flushed; records still in
  // the memtable/WAL are not counted).
  uint64_t SstBytes(std::string_view cf) const;
  void Flush();
  // Whether RocksDB has a compaction running or due (none after a background error, which stops
  // them); WaitForCompactions sleeps until it has none.
  bool CompactionsPending() const;
  int Level0Files(std::string_view cf) const;
  void WaitForCompactions() const;

  // Secondary instances: replays what the writer committed since the last call (whole
  // WriteBatches, so whole samples); returns whether the sequence number moved.
  bool TryCatchUpWithPrimary();
  // The last sequence number this handle sees (one per committed WriteBatch and key written).
  uint64_t LatestSequence() const;
  // Bulk load: moves SST files written with rocksdb::SstFileWriter (sorted keys, this column
  // family) into the store.
  void IngestExternalFiles(std::string_view cf, const std::vector<std::string>& files);

 private:
  FeatureStore() = default;
  rocksdb::ColumnFamilyHandle* Cf(std::string_view name) const;
  // Throws StoreWriteError if an earlier write failed; call before every write.
  void CheckWritable() const;
  // Throws StoreWriteError (and refuses later writes) when a write's status is not ok.
  void CheckWrite(const rocksdb::Status& status, const std::string& what);

  std::filesystem::path dir_;
  StoreOptions options_;
  int version_ = kSchemaVersionUnknown;
  int upgraded_from_ = 0;
  std::unique_ptr<rocksdb::DB> db_;
  std::map<std::string, rocksdb::ColumnFamilyHandle*, std::less<>> cfs_;
  std::vector<rocksdb::ColumnFamilyHandle*> handles_;
  std::string write_error_;  // the first failed write's message; empty while writes succeed
};

}  // namespace textile::store
