#include "indexer/store/feature_store.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <set>
#include <stdexcept>
#include <string_view>
#include <thread>

#include <nlohmann/json.hpp>
#include <rocksdb/db.h>
#include <rocksdb/env.h>
#include <rocksdb/listener.h>
#include <rocksdb/options.h>
#include <rocksdb/write_batch.h>

#include "indexer/store/rocksdb_options.h"
#include "indexer/store/schema.h"
#include "indexer/store/sst_batch.h"

namespace textile::store {
namespace fs = std::filesystem;
namespace {

// RocksDB's own log goes to stderr ("rocksdb: ..."), not to a LOG file in the store directory:
// readers then write nothing there, and a full disk is not written to again. Debian's librocksdb
// is built with assertions, and its file writer asserts on the next append after a failed one
// (WritableFileWriter::AssertFalseAndGetStatusForPrevError): with the LOG on a full disk the job
// died of SIGABRT in RocksDB's own threads instead of stopping with the cause.
class StderrLogger : public rocksdb::Logger {
 public:
  // Warnings that say nothing an operator can act on. Files the indexer ingests (SstFileWriter)
  // carry no unique id in the MANIFEST, so every reader of an ingested store would print the
  // first on open; RocksDB still verifies the files that have one.
  static bool Benign(std::string_view line) {
    static constexpr std::string_view kBenign[] = {
        "At least one SST file opened without unique ID to verify",
    };
    for (std::string_view benign : kBenign)
      if (line.find(benign) != std::string_view::npos) return true;
    return false;
  }

  StderrLogger() : rocksdb::Logger(rocksdb::InfoLogLevel::WARN_LEVEL) {}
  void Logv(const char* format, va_list ap) override {
    Logv(rocksdb::InfoLogLevel::WARN_LEVEL, format, ap);
  }
  void Logv(const rocksdb::InfoLogLevel level, const char* format, va_list ap) override {
    if (level < GetInfoLogLevel()) return;
    char line[2048];
    const int n = std::vsnprintf(line, sizeof(line), format, ap);
    int end = std::clamp(n, 0, static_cast<int>(sizeof(line)) - 1);
    while (end > 0 && line[end - 1] == '\n') --end;
    if (Benign(std::string_view(line, size_t(end)))) return;
    std::fprintf(stderr, "rocksdb: %.*s\n", end, line);
  }
};

// After a background error (a flush or compaction that found the disk full or a file corrupt)
// the store takes no more writes in this process (StoreWriteError); RocksDB's automatic recovery
// would keep polling and writing files whose writers are in an error state (the assertion above).
class NoAutoRecovery : public rocksdb::EventListener {
 public:
  void OnErrorRecoveryBegin(rocksdb::BackgroundErrorReason, rocksdb::Status,
                            bool* auto_recovery) override {
    *auto_recovery = false;
  }
};

// What an operator can do about a status, appended to the message.
std::string Advice(const rocksdb::Status& status) {
  if (status.IsCorruption())
    return " (the store's files are damaged: restore the directory from a backup, or index into a "
           "new --db)";
  if (status.IsNoSpace() || status.ToString().find("File too large") != std::string::npos)
    return " (free space on the disk or raise the file size limit)";
  if (status.ToString().find("Read-only file system") != std::string::npos ||
      status.ToString().find("Permission denied") != std::string::npos)
    return " (the store directory is not writable)";
  return "";
}

void Check(const rocksdb::Status& status, const fs::path& dir, const std::string& what) {
  if (!status.ok())
    throw StoreError("feature store " + dir.string() + ": " + what + ": " + status.ToString() +
                     Advice(status));
}

std::string SchemaValue() {
  return nlohmann::json{{"format", kSchemaFormat}, {"version", kSchemaVersion}}.dump();
}

bool StartsWith(const rocksdb::Slice& key, const std::string& prefix) {
  return key.starts_with(rocksdb::Slice(prefix));
}

}  // namespace

std::unique_ptr<FeatureStore> FeatureStore::Open(const fs::path& dir, const StoreOptions& options) {
  std::unique_ptr<FeatureStore> store(new FeatureStore());
  store->dir_ = dir;
  store->options_ = options;

  rocksdb::DBOptions db_options = StoreDbOptions();
  db_options.create_if_missing = options.create_if_missing;
  db_options.create_missing_column_families = !options.read_only;
  const bool secondary = !options.secondary_dir.empty();
  if (secondary) {
    // A secondary follows the writer's MANIFEST and WAL; RocksDB requires it to keep every table
    // file open (max_open_files = -1) so files the writer deletes stay readable.
    db_options.max_open_files = -1;
    // Every TryCatchUpWithPrimary rebuilds each column family's version and opens its table
    // files with this many threads, started and joined per call (RocksDB's VersionBuilder::
    // LoadTableHandlers): with the default 16, a server catching up every few seconds creates
    // hundreds of threads a minute for files it already has open. One opens them on the caller.
    db_options.max_file_opening_threads = 1;
    db_options.create_if_missing = false;
    db_options.create_missing_column_families = false;
    store->options_.read_only = true;
  }
  db_options.info_log = std::make_shared<StderrLogger>();
  db_options.compaction_service = options.compaction_service;
  db_options.listeners.push_back(std::make_shared<NoAutoRecovery>());
  // A WAL whose tail was torn (a crash, a full disk) replays up to its last whole record, so every
  // sample committed before the tear is kept; RocksDB's default, pinned because the indexer's
  // resume relies on it.
  db_options.wal_recovery_mode = rocksdb::WALRecoveryMode::kPointInTimeRecovery;

  // A new store's directory first: RocksDB warns about listing a missing one. A failure here is
  // reported by the open below with RocksDB's cause.
  std::error_code ignored;
  if (options.create_if_missing && !options.read_only && !secondary)
    fs::create_directories(dir, ignored);
  // Open every column family that exists (RocksDB requires it) plus any of ours that is missing.
  std::vector<std::string> existing;
  const bool exists =
      rocksdb::DB::ListColumnFamilies(db_options, dir.string(), &existing).ok();
  if (!exists && (options.read_only || secondary || !options.create_if_missing))
    throw StoreError("feature store " + dir.string() + ": no database here");
  std::set<std::string> names(existing.begin(), existing.end());
  names.insert(rocksdb::kDefaultColumnFamilyName);
  if (!options.read_only && !secondary)
    for (auto cf : kColumnFamilies) names.emplace(cf);
  std::vector<rocksdb::ColumnFamilyDescriptor> descriptors;
  for (const auto& name : names) {
    descriptors.emplace_back(name, StoreColumnFamilyOptions(name));
    if (options.compaction_service) {
      // RocksDB's write stalls would hold the writer's thread, which hands the compactions that
      // end them to the workers: a deadlock. The writer defers its ingests itself instead while
      // the features have many level-0 files (Level0Files; index_job.cc, Writer::IngestPending).
      rocksdb::ColumnFamilyOptions& cf = descriptors.back().options;
      cf.level0_slowdown_writes_trigger = cf.level0_stop_writes_trigger = 1 << 30;
      cf.soft_pending_compaction_bytes_limit = cf.hard_pending_compaction_bytes_limit = 0;
    }
  }

  rocksdb::DB* raw = nullptr;
  rocksdb::Status status;
  if (secondary) {
    std::error_code ec;
    fs::create_directories(options.secondary_dir, ec);
    status = rocksdb::DB::OpenAsSecondary(db_options, dir.string(), options.secondary_dir.string(),
                                          descriptors, &store->handles_, &raw);
  } else if (options.read_only) {
    status = rocksdb::DB::OpenForReadOnly(db_options, dir.string(), descriptors, &store->handles_,
                                          &raw);
  } else {
    status = rocksdb::DB::Open(db_options, dir.string(), descriptors, &store->handles_, &raw);
  }
  // RocksDB's messages (env/fs_posix.cc): "While lock file" when flock fails (another process),
  // "lock hold by current process" for a second open in this one; "while open a file for lock"
  // is a file system refusal (read-only, permissions), not a lock held.
  if (status.IsIOError() && (status.ToString().find("While lock file") != std::string::npos ||
                             status.ToString().find("lock hold by current") != std::string::npos))
    throw StoreError("feature store " + dir.string() +
                     ": locked by another process (RocksDB allows one writer; in an MPI job only "
                     "rank 0 opens the store): " + status.ToString());
  Check(status, dir, "open");
  store->db_.reset(raw);
  for (auto* handle : store->handles_) store->cfs_[handle->GetName()] = handle;

  // Schema check: a new database gets ours; an existing one must carry a version we read.
  std::string schema;
  status = store->db_->Get(rocksdb::ReadOptions(), std::string(kSchemaKey), &schema);
  if (status.IsNotFound()) {
    if (exists && existing.size() > 1)
      throw StoreError("feature store " + dir.string() +
                       ": database has column families but no 'schema' key; not a textile store");
    if (options.read_only || secondary)
      throw StoreError("feature store " + dir.string() + ": no 'schema' key");
    store->CheckWrite(
        store->db_->Put(rocksdb::WriteOptions(), std::string(kSchemaKey), SchemaValue()),
        "write schema");
    store->version_ = kSchemaVersion;
  } else {
    Check(status, dir, "read schema");
    int version = -1;
    std::string format;
    try {
      const auto j = nlohmann::json::parse(schema);
      format = j.at("format").get<std::string>();
      // A JSON integer exactly: get<int>() alone would read 1.5 as version 1.
      const nlohmann::json& v = j.at("version");
      if (!v.is_number_integer() || v.get<int64_t>() != v.get<int>())
        throw std::invalid_argument("version");
      version = v.get<int>();
    } catch (const std::exception&) {
      throw StoreError("feature store " + dir.string() + ": unreadable schema key '" + schema + "'");
    }
    if (format != kSchemaFormat || version < kOldestSchemaVersion || version > kSchemaVersion)
      throw StoreError("feature store " + dir.string() + ": schema " + format + " version " +
                       std::to_string(version) + " is not supported (this build reads " +
                       std::string(kSchemaFormat) + " versions " +
                       std::to_string(kOldestSchemaVersion) + " to " +
                       std::to_string(kSchemaVersion) +
                       "); re-index into a new directory or use a matching build");
    store->version_ = version;
    if (version != kSchemaVersion && !options.read_only && !secondary) {
      // schema.h: everything a version-1 store holds reads the same; its writer re-indexes.
      // Readers (read-only and secondary instances, which RocksDB does not let write) read it
      // as it is.
      Check(store->db_->Put(rocksdb::WriteOptions(), std::string(kSchemaKey), SchemaValue()), dir,
            "upgrade schema");
      store->upgraded_from_ = version;
      store->version_ = kSchemaVersion;
    }
  }
  for (auto cf : kColumnFamilies)
    if (!store->cfs_.count(cf))
      throw StoreError("feature store " + dir.string() + ": column family '" + std::string(cf) +
                       "' missing");
  return store;
}

FeatureStore::~FeatureStore() {
  if (!db_) return;
  for (auto* handle : handles_) db_->DestroyColumnFamilyHandle(handle);
  db_->Close();
}

void FeatureStore::CheckWritable() const {
  if (options_.read_only)
    throw StoreWriteError("feature store " + dir_.string() + ": opened read-only");
  if (!write_error_.empty())
    throw StoreWriteError(write_error_ + " [no writes accepted since]");
}

void FeatureStore::CheckWrite(const rocksdb::Status& status, const std::string& what) {
  if (status.ok()) return;
  write_error_ =
      "feature store " + dir_.string() + ": " + what + ": " + status.ToString() + Advice(status);
  throw StoreWriteError(write_error_);
}

rocksdb::ColumnFamilyHandle* FeatureStore::Cf(std::string_view name) const {
  auto it = cfs_.find(name);
  if (it == cfs_.end()) throw StoreError("feature store: no column family " + std::string(name));
  return it->second;
}

void FeatureStore::Commit(SampleRecords records) {
  if (records.meta.id().empty()) throw StoreError("feature store: Commit without a sample id");
  CheckWritable();
  SampleRows rows = ToRows(std::move(records));
  const std::string& id = rows.id;
  rocksdb::WriteBatch batch;
  std::set<std::string> map_keys, feature_keys;
  for (const auto& [key, value] : rows.maps) {
    map_keys.insert(key);
    Check(batch.Put(Cf(kMapsCf), key, value), dir_, "batch");
  }
  for (const auto& [key, value] : rows.features) {
    feature_keys.insert(key);
    Check(batch.Put(Cf(kFeaturesCf), key, value), dir_, "batch");
  }
  if (auto old = GetSample(id)) {
    for (const auto& key : old->map_keys())
      if (!map_keys.count(key)) Check(batch.Delete(Cf(kMapsCf), key), dir_, "batch");
    for (const auto& key : old->feature_keys())
      if (!feature_keys.count(key)) Check(batch.Delete(Cf(kFeaturesCf), key), dir_, "batch");
  }
  Check(batch.Put(Cf(kSamplesCf), id, rows.meta.SerializeAsString()), dir_, "batch");
  Check(batch.Delete(Cf(kErrorsCf), SampleErrorKey(id)), dir_, "batch");
  rocksdb::WriteOptions write;
  write.sync = options_.sync;
  CheckWrite(db_->Write(write, &batch), "commit sample " + id);
}

void FeatureStore::Ingest(const SstBatch& batch, const std::vector<std::string>& clear_errors) {
  Ingest(std::vector<SstBatch>{batch}, clear_errors);
}

void FeatureStore::Ingest(const std::vector<SstBatch>& batches,
                          const std::vector<std::string>& clear_errors) {
  if (options_.read_only) throw StoreError("feature store " + dir_.string() + ": read-only");
  size_t samples = 0;
  for (const auto& batch : batches) samples += batch.sample_ids.size();
  if (samples == 0) return;
  CheckWritable();
  // First, in one WriteBatch: a replaced sample's keys that its new version lacks, and its meta
  // without them and without its content hash, so that if the job dies before the ingest the
  // old version is still whole and the rerun re-indexes it; errors the batch clears. Usually
  // empty (a fresh catalogue, or a re-index with the same kinds of records).
  rocksdb::WriteBatch before;
  for (const auto& batch : batches) {
    for (const auto& replaced : batch.replaced) {
      auto old = GetSample(replaced.id);
      if (!old) continue;
      const std::set<std::string> maps(replaced.map_keys.begin(), replaced.map_keys.end());
      const std::set<std::string> features(replaced.feature_keys.begin(),
                                           replaced.feature_keys.end());
      proto::SampleMeta kept = *old;
      kept.clear_map_keys();
      kept.clear_feature_keys();
      kept.clear_content_hash();
      bool stale = false;
      for (const auto& key : old->map_keys()) {
        if (maps.count(key)) kept.add_map_keys(key);
        else Check(before.Delete(Cf(kMapsCf), key), dir_, "batch"), stale = true;
      }
      for (const auto& key : old->feature_keys()) {
        if (features.count(key)) kept.add_feature_keys(key);
        else Check(before.Delete(Cf(kFeaturesCf), key), dir_, "batch"), stale = true;
      }
      if (stale)
        Check(before.Put(Cf(kSamplesCf), replaced.id, kept.SerializeAsString()), dir_, "batch");
    }
  }
  for (const auto& id : clear_errors)
    Check(before.Delete(Cf(kErrorsCf), SampleErrorKey(id)), dir_, "batch");
  rocksdb::WriteOptions write;
  write.sync = options_.sync;
  if (before.Count() > 0) CheckWrite(db_->Write(write, &before), "before ingest");

  std::vector<rocksdb::IngestExternalFileArg> args;
  std::string first;
  for (const auto& batch : batches) {
    for (const auto& file : batch.files) {
      if (first.empty()) first = file.path;
      auto it = std::find_if(args.begin(), args.end(),
                             [&](const auto& a) { return a.column_family == Cf(file.cf); });
      if (it == args.end()) {
        args.emplace_back();
        it = args.end() - 1;
        it->column_family = Cf(file.cf);
        it->options.move_files = true;
        it->options.write_global_seqno = false;  // RocksDB's advice for new stores (options.h)
      }
      it->external_files.push_back(file.path);
    }
  }
  // One MANIFEST record for every column family: all of the batches' samples or none.
  CheckWrite(db_->IngestExternalFiles(args),
             "ingest " + std::to_string(samples) + " samples from " +
                 (first.empty() ? std::string("?") : first));
}

void FeatureStore::DeleteSample(const std::string& id) {
  CheckWritable();
  rocksdb::WriteBatch batch;
  if (auto old = GetSample(id)) {
    for (const auto& key : old->map_keys()) Check(batch.Delete(Cf(kMapsCf), key), dir_, "batch");
    for (const auto& key : old->feature_keys())
      Check(batch.Delete(Cf(kFeaturesCf), key), dir_, "batch");
  }
  Check(batch.Delete(Cf(kSamplesCf), id), dir_, "batch");
  Check(batch.Delete(Cf(kErrorsCf), SampleErrorKey(id)), dir_, "batch");
  rocksdb::WriteOptions write;
  write.sync = options_.sync;
  CheckWrite(db_->Write(write, &batch), "delete sample " + id);
}

std::optional<proto::SampleMeta> FeatureStore::GetSample(const std::string& id) const {
  std::string value;
  const auto status = db_->Get(rocksdb::ReadOptions(), Cf(kSamplesCf), id, &value);
  if (status.IsNotFound()) return std::nullopt;
  Check(status, dir_, "get sample " + id);
  proto::SampleMeta meta;
  if (!meta.ParseFromString(value)) throw StoreError("feature store: corrupt SampleMeta " + id);
  return meta;
}

std::vector<proto::SampleMeta> FeatureStore::ListSamples() const {
  std::vector<proto::SampleMeta> out;
  for (const auto& [key, value] : Scan(kSamplesCf)) {
    proto::SampleMeta meta;
    if (!meta.ParseFromString(value)) throw StoreError("feature store: corrupt SampleMeta " + key);
    out.push_back(std::move(meta));
  }
  return out;
}

std::map<std::string, std::string> FeatureStore::SampleHashes() const {
  std::map<std::string, std::string> out;
  for (const auto& meta : ListSamples()) out[meta.id()] = meta.content_hash();
  return out;
}

std::optional<proto::Map> FeatureStore::GetMap(const std::string& id, const std::string& kind) const {
  std::string value;
  const auto status = db_->Get(rocksdb::ReadOptions(), Cf(kMapsCf), MapKey(id, kind), &value);
  if (status.IsNotFound()) return std::nullopt;
  Check(status, dir_, "get map");
  proto::Map map;
  if (!map.ParseFromString(value))
    throw StoreError("feature store " + dir_.string() + ": corrupt Map " + MapKey(id, kind));
  return map;
}

std::vector<proto::FeatureVector> FeatureStore::LoadFeatures(const std::string& method,
                                                             const std::string& data) const {
  std::vector<proto::FeatureVector> out;
  ForEachFeature(method, data, [&](const proto::FeatureVector& f) { out.push_back(f); });
  return out;
}

void FeatureStore::ForEachFeature(const std::string& method, const std::string& data,
                                  const std::function<void(const proto::FeatureVector&)>& fn,
                                  std::string_view from_id, std::string_view to_id) const {
  proto::FeatureVector f;
  ForEachFeatureRecord(
      method, data,
      [&](std::string_view key, std::string_view value) {
        if (!f.ParseFromArray(value.data(), static_cast<int>(value.size())))
          throw StoreError("feature store: corrupt FeatureVector " + std::string(key));
        fn(f);
      },
      from_id, to_id);
}

void FeatureStore::ForEachFeatureRecord(
    const std::string& method, const std::string& data,
    const std::function<void(std::string_view key, std::string_view value)>& fn,
    std::string_view from_id, std::string_view to_id) const {
  const std::string prefix = FeaturePrefix(method, data);
  const std::string end = to_id.empty() ? "" : prefix + std::string(to_id);
  rocksdb::ReadOptions read;
  read.fill_cache = false;  // one pass; the caller keeps what it needs
  std::unique_ptr<rocksdb::Iterator> it(db_->NewIterator(read, Cf(kFeaturesCf)));
  for (it->Seek(prefix + std::string(from_id));
       it->Valid() && StartsWith(it->key(), prefix) && (end.empty() || it->key().compare(end) < 0);
       it->Next())
    fn(std::string_view(it->key().data(), it->key().size()),
       std::string_view(it->value().data(), it->value().size()));
  Check(it->status(), dir_, "scan features");
}

void FeatureStore::ForEachSample(const std::function<void(const proto::SampleMeta&)>& fn) const {
  rocksdb::ReadOptions read;
  read.fill_cache = false;
  std::unique_ptr<rocksdb::Iterator> it(db_->NewIterator(read, Cf(kSamplesCf)));
  proto::SampleMeta meta;
  for (it->SeekToFirst(); it->Valid(); it->Next()) {
    if (!meta.ParseFromArray(it->value().data(), static_cast<int>(it->value().size())))
      throw StoreError("feature store: corrupt SampleMeta " + it->key().ToString());
    fn(meta);
  }
  Check(it->status(), dir_, "scan samples");
}

std::vector<std::pair<std::string, std::string>> FeatureStore::ListFeatureTables() const {
  std::vector<std::pair<std::string, std::string>> out;
  std::unique_ptr<rocksdb::Iterator> it(db_->NewIterator(rocksdb::ReadOptions(), Cf(kFeaturesCf)));
  for (it->SeekToFirst(); it->Valid();) {
    const std::string key = it->key().ToString();
    const auto first = key.find('/');
    const auto second = first == std::string::npos ? first : key.find('/', first + 1);
    if (second == std::string::npos) {  // not a method/data/id key: step over it
      it->Next();
      continue;
    }
    out.emplace_back(key.substr(0, first), key.substr(first + 1, second - first - 1));
    // '/' + 1 == '0': the first key after every "method/data/..." key.
    it->Seek(key.substr(0, second) + "0");
  }
  Check(it->status(), dir_, "scan features");
  return out;
}

std::optional<proto::FeatureVector> FeatureStore::GetFeature(const std::string& method,
                                                             const std::string& data,
                                                             const std::string& id) const {
  std::string value;
  // Read once by the query service's loader, which keeps the vector in its tables: caching the
  // block as well would only fill RocksDB's block cache with a copy at every catch-up.
  rocksdb::ReadOptions read;
  read.fill_cache = false;
  const auto status = db_->Get(read, Cf(kFeaturesCf), FeatureKey(method, data, id), &value);
  if (status.IsNotFound()) return std::nullopt;
  Check(status, dir_, "get feature");
  proto::FeatureVector f;
  if (!f.ParseFromString(value)) throw StoreError("feature store: corrupt FeatureVector");
  return f;
}

void FeatureStore::PutError(const ErrorRecord& e) {
  CheckWritable();
  nlohmann::json j{{"sample", e.sample}, {"stage", e.stage}, {"cause", e.cause},
                   {"unix_ms", e.unix_ms}, {"job", e.job}};
  rocksdb::WriteOptions write;
  write.sync = options_.sync;
  CheckWrite(db_->Put(write, Cf(kErrorsCf), e.key, j.dump()), "put error " + e.key);
}

void FeatureStore::DeleteErrorsWithPrefix(const std::string& prefix) {
  CheckWritable();
  rocksdb::WriteBatch batch;
  std::unique_ptr<rocksdb::Iterator> it(db_->NewIterator(rocksdb::ReadOptions(), Cf(kErrorsCf)));
  for (it->Seek(prefix); it->Valid() && StartsWith(it->key(), prefix); it->Next())
    Check(batch.Delete(Cf(kErrorsCf), it->key()), dir_, "batch");
  Check(it->status(), dir_, "scan errors");
  CheckWrite(db_->Write(rocksdb::WriteOptions(), &batch), "delete errors");
}

namespace {

// A JSON integer field, 0 when absent. A float is taken only when it is a whole number inside
// int64's range: converting one outside it is undefined behaviour (C++20 [conv.fpint]).
int64_t IntegerField(const nlohmann::json& j, const char* name) {
  const auto it = j.find(name);
  if (it == j.end()) return 0;
  if (it->is_number_unsigned()) {
    if (it->get<uint64_t>() > uint64_t(std::numeric_limits<int64_t>::max()))
      throw std::out_of_range(std::string(name) + " is beyond a 64-bit integer");
    return int64_t(it->get<uint64_t>());
  }
  if (it->is_number_integer()) return it->get<int64_t>();
  if (!it->is_number_float()) throw std::invalid_argument(std::string(name) + " is not a number");
  const double x = it->get<double>();
  // -2^63 is exact in a double; 2^63 is the first value past the range.
  if (!(x >= -9223372036854775808.0 && x < 9223372036854775808.0) || x != std::trunc(x))
    throw std::out_of_range(std::string(name) + " is not an integer in a 64-bit range");
  return int64_t(x);
}

}  // namespace

ErrorRecord DecodeErrorRecord(const std::string& key, const std::string& value) {
  ErrorRecord e;
  e.key = key;
  try {
    const auto j = nlohmann::json::parse(value);
    e.sample = j.value("sample", "");
    e.stage = j.value("stage", "");
    e.cause = j.value("cause", "");
    e.unix_ms = IntegerField(j, "unix_ms");
    e.job = j.value("job", "");
  } catch (const std::exception&) {  // not JSON, not an object, or a field of another type
    e = ErrorRecord{key, "", "", value, 0, ""};
  }
  return e;
}

std::string JobState(const std::string& record) {
  const auto j = nlohmann::json::parse(record, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return "";
  const auto state = j.find("state");
  return state != j.end() && state->is_string() ? state->get<std::string>() : "";
}

std::vector<ErrorRecord> FeatureStore::ListErrors() const {
  std::vector<ErrorRecord> out;
  for (const auto& [key, value] : Scan(kErrorsCf)) out.push_back(DecodeErrorRecord(key, value));
  return out;
}

void FeatureStore::PutJob(const std::string& id, const std::string& json) {
  CheckWritable();
  rocksdb::WriteOptions write;
  write.sync = options_.sync;
  CheckWrite(db_->Put(write, Cf(kJobsCf), id, json), "put job " + id);
}

std::optional<std::string> FeatureStore::GetJob(const std::string& id) const {
  std::string value;
  const auto status = db_->Get(rocksdb::ReadOptions(), Cf(kJobsCf), id, &value);
  if (status.IsNotFound()) return std::nullopt;
  Check(status, dir_, "get job");
  return value;
}

std::vector<std::pair<std::string, std::string>> FeatureStore::Scan(std::string_view cf) const {
  std::vector<std::pair<std::string, std::string>> out;
  ForEach(cf, [&](std::string_view key, std::string_view value) { out.emplace_back(key, value); });
  return out;
}

void FeatureStore::ForEach(
    std::string_view cf,
    const std::function<void(std::string_view key, std::string_view value)>& fn) const {
  std::unique_ptr<rocksdb::Iterator> it(db_->NewIterator(rocksdb::ReadOptions(), Cf(cf)));
  for (it->SeekToFirst(); it->Valid(); it->Next())
    fn(std::string_view(it->key().data(), it->key().size()),
       std::string_view(it->value().data(), it->value().size()));
  Check(it->status(), dir_, "scan " + std::string(cf));
}

void FeatureStore::PutSetting(const std::string& key, const std::string& value) {
  CheckWritable();
  if (key == kSchemaKey) throw StoreError("feature store " + dir_.string() + ": '" + key + "' is not a setting");
  rocksdb::WriteOptions write;
  write.sync = true;  // rare and small: a setting survives a power cut once this returns
  CheckWrite(db_->Put(write, db_->DefaultColumnFamily(), key, value), "put setting " + key);
}

void FeatureStore::DeleteSetting(const std::string& key) {
  CheckWritable();
  rocksdb::WriteOptions write;
  write.sync = true;
  CheckWrite(db_->Delete(write, db_->DefaultColumnFamily(), key), "delete setting " + key);
}

std::optional<std::string> FeatureStore::GetSetting(const std::string& key) const {
  std::string value;
  const auto status = db_->Get(rocksdb::ReadOptions(), db_->DefaultColumnFamily(), key, &value);
  if (status.IsNotFound()) return std::nullopt;
  Check(status, dir_, "get setting " + key);
  return value;
}

std::optional<std::string> FeatureStore::GetRaw(std::string_view cf, const std::string& key) const {
  std::string value;
  const auto status = db_->Get(rocksdb::ReadOptions(), Cf(cf), key, &value);
  if (status.IsNotFound()) return std::nullopt;
  Check(status, dir_, "get " + std::string(cf) + " " + key);
  return value;
}

uint64_t FeatureStore::SstBytes(std::string_view cf) const {
  uint64_t bytes = 0;
  db_->GetIntProperty(Cf(cf), rocksdb::DB::Properties::kTotalSstFilesSize, &bytes);
  return bytes;
}

uint64_t FeatureStore::DiskBytes() const {
  uint64_t total = 0;
  std::error_code ec;
  for (const auto& entry : fs::recursive_directory_iterator(dir_, ec))
    if (entry.is_regular_file(ec)) total += entry.file_size(ec);
  return total;
}

bool FeatureStore::TryCatchUpWithPrimary() {
  const uint64_t before = LatestSequence();
  Check(db_->TryCatchUpWithPrimary(), dir_, "catch up with the writer");
  return LatestSequence() != before;
}

uint64_t FeatureStore::LatestSequence() const { return db_->GetLatestSequenceNumber(); }

void FeatureStore::IngestExternalFiles(std::string_view cf, const std::vector<std::string>& files) {
  if (options_.read_only) throw StoreError("feature store " + dir_.string() + ": read-only");
  rocksdb::IngestExternalFileOptions ingest;
  ingest.move_files = true;
  Check(db_->IngestExternalFile(Cf(cf), files, ingest), dir_, "ingest " + std::string(cf));
}

void FeatureStore::Flush() {
  if (options_.read_only) return;
  CheckWritable();
  rocksdb::FlushOptions flush;
  CheckWrite(db_->Flush(flush, handles_), "flush");
}

int FeatureStore::Level0Files(std::string_view cf) const {
  uint64_t files = 0;
  db_->GetIntProperty(Cf(cf), rocksdb::DB::Properties::kNumFilesAtLevelPrefix + std::string("0"),
                      &files);
  return static_cast<int>(files);
}

bool FeatureStore::CompactionsPending() const {
  uint64_t errors = 0, running = 0;
  db_->GetIntProperty(rocksdb::DB::Properties::kBackgroundErrors, &errors);
  if (errors > 0) return false;
  db_->GetIntProperty(rocksdb::DB::Properties::kNumRunningCompactions, &running);
  if (running > 0) return true;
  for (rocksdb::ColumnFamilyHandle* cf : handles_) {
    uint64_t due = 0;
    db_->GetIntProperty(cf, rocksdb::DB::Properties::kCompactionPending, &due);
    if (due > 0) return true;
  }
  return false;
}

void FeatureStore::WaitForCompactions() const {
  while (CompactionsPending()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

}  // namespace textile::store
