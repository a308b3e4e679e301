#include "indexer/store/sst_batch.h"

#include <algorithm>
#include <cstdio>

#include <fcntl.h>
#include <unistd.h>

#include <rocksdb/env.h>
#include <rocksdb/file_system.h>
#include <rocksdb/sst_file_writer.h>

#include "indexer/store/byte_codec.h"
#include "indexer/store/store_error.h"
#include "indexer/store/rocksdb_options.h"
#include "indexer/store/schema.h"

namespace textile::store {
namespace fs = std::filesystem;
namespace {

void PutStrings(ByteWriter* out, const std::vector<std::string>& strings) {
  out->Put<uint64_t>(strings.size());
  for (const auto& s : strings) out->PutBytes(s);
}

std::vector<std::string> GetStrings(ByteReader* in) {
  std::vector<std::string> out(in->Get<uint64_t>());
  for (auto& s : out) s = in->Bytes();
  return out;
}

uint64_t Bytes(const std::pair<std::string, std::string>& row) {
  return row.first.size() + row.second.size();
}

// A staging file as SstFileWriter writes it, but without the fdatasync of its Finish. The sync is
// the ingest's to make: FeatureStore::Ingest moves the files in (move_files), and RocksDB 7.8's
// ExternalSstFileIngestionJob::Prepare then, for every file it links into the store, reopens the
// link and syncs it ("It is unsafe to assume application had sync the file and file directory
// before ingest the file") and fsyncs the store's directory, all before the MANIFEST edit that
// makes the file part of the store is written and synced (strace of a job: link, fdatasync of the
// link, fsync of the directory, then the MANIFEST's fdatasync). A staging file itself is never
// read after a crash: whatever a killed job left in staging/ is deleted by the next job's writer.
// So the writer's own sync only wrote the same pages a first time and waited for the disk
// (~1.3 ms of a worker's wall per 256 x 256 sample). Its Sync only
// starts the pages' writeback, without waiting (sync_file_range SYNC_FILE_RANGE_WRITE, RocksDB's
// RangeSync): the ingest's fdatasync on the writer rank then finds them written instead of
// writing them itself, which was ~60 % of rank 0's main-thread CPU at 16 ranks (perf).
class UnsyncedFile : public rocksdb::FSWritableFileOwnerWrapper {
 public:
  using FSWritableFileOwnerWrapper::FSWritableFileOwnerWrapper;
  rocksdb::IOStatus Sync(const rocksdb::IOOptions& options, rocksdb::IODebugContext* dbg) override {
    return target()->RangeSync(0, 0, options, dbg);  // 0 bytes: to the end of the file
  }
  rocksdb::IOStatus Fsync(const rocksdb::IOOptions& options, rocksdb::IODebugContext* dbg) override {
    return Sync(options, dbg);
  }
  rocksdb::IOStatus RangeSync(uint64_t, uint64_t, const rocksdb::IOOptions&,
                              rocksdb::IODebugContext*) override {
    return rocksdb::IOStatus::OK();
  }
};

class StagingFileSystem : public rocksdb::FileSystemWrapper {
 public:
  StagingFileSystem() : FileSystemWrapper(rocksdb::FileSystem::Default()) {}
  const char* Name() const override { return "TextileStagingFileSystem"; }
  rocksdb::IOStatus NewWritableFile(const std::string& path, const rocksdb::FileOptions& options,
                                    std::unique_ptr<rocksdb::FSWritableFile>* file,
                                    rocksdb::IODebugContext* dbg) override {
    std::unique_ptr<rocksdb::FSWritableFile> target;
    const rocksdb::IOStatus status = target_->NewWritableFile(path, options, &target, dbg);
    if (status.ok()) *file = std::make_unique<UnsyncedFile>(std::move(target));
    return status;
  }
};

// The staging files' write buffer: the small rows (features, samples) are gathered into writes
// of this size, anything larger is written straight from the table builder's block.
constexpr size_t kWriteBufferBytes = 64 << 10;

// A batch's maps file (the float and GPU maps: ~9.5 MB a 512 x 512 sample, 95 % of its bytes) is
// written once and not read again by the job: its pages would only fill the page cache. So the
// writer keeps it open and drops its pages (POSIX_FADV_DONTNEED) just before it writes the next
// batch, which then gets pages the kernel has just freed. By then the file is clean: its Sync
// started the writeback and the ingest's fdatasync ended it (pages still dirty are left, as the
// call does). On a VM with free page reporting a page the kernel has not used for a while costs
// ~7 us to fill (the host takes freed memory back, Firecracker's free page reporting: `dd` of a new
// 512 MB file 0.8-1.1 s of system CPU, 0.14 s over pages just freed), and at 512 x 512 the store
// stage went from 9.1-9.3 to 6.7-8.0 ms of CPU a sample.
int KeepOpen(const std::string& path) { return ::open(path.c_str(), O_RDONLY | O_CLOEXEC); }

void DropPages(int* fd) {
  if (*fd < 0) return;
  ::posix_fadvise(*fd, 0, 0, POSIX_FADV_DONTNEED);  // advice only: its failure changes nothing
  ::close(*fd);
  *fd = -1;
}

rocksdb::Env* StagingEnv() {
  static const std::unique_ptr<rocksdb::Env> env =
      rocksdb::NewCompositeEnv(std::make_shared<StagingFileSystem>());
  return env.get();
}

}  // namespace

std::string SstBatch::Serialize() const {
  ByteWriter out;
  out.Put<uint64_t>(files.size());
  for (const auto& f : files) out.PutBytes(f.cf), out.PutBytes(f.path);
  PutStrings(&out, sample_ids);
  out.Put<uint64_t>(replaced.size());
  for (const auto& r : replaced) {
    out.PutBytes(r.id);
    PutStrings(&out, r.map_keys);
    PutStrings(&out, r.feature_keys);
  }
  out.Put(bytes);
  return out.Take();
}

SstBatch SstBatch::Parse(std::string_view bytes) {
  ByteReader in(bytes, "SstBatch");
  SstBatch b;
  b.files.resize(in.Get<uint64_t>());
  for (auto& f : b.files) f.cf = in.Bytes(), f.path = in.Bytes();
  b.sample_ids = GetStrings(&in);
  b.replaced.resize(in.Get<uint64_t>());
  for (auto& r : b.replaced) {
    r.id = in.Bytes();
    r.map_keys = GetStrings(&in);
    r.feature_keys = GetStrings(&in);
  }
  b.bytes = in.Get<uint64_t>();
  if (!in.AtEnd()) throw std::runtime_error("SstBatch: trailing bytes");
  return b;
}

fs::path StagingDir(const fs::path& db) { return db / "staging"; }

SstBatchWriter::SstBatchWriter(fs::path dir, std::string prefix)
    : dir_(std::move(dir)), prefix_(std::move(prefix)) {}

SstBatchWriter::~SstBatchWriter() {
  if (previous_maps_fd_ >= 0) ::close(previous_maps_fd_);  // possibly still being ingested
}

void SstBatchWriter::Add(SampleRecords records, bool replaces) {
  SampleRows rows = ToRows(std::move(records));
  if (replaces)
    replaced_.push_back({rows.id,
                         {rows.meta.map_keys().begin(), rows.meta.map_keys().end()},
                         {rows.meta.feature_keys().begin(), rows.meta.feature_keys().end()}});
  for (auto& row : rows.maps) bytes_ += Bytes(row), maps_.push_back(std::move(row));
  for (auto& row : rows.features) bytes_ += Bytes(row), features_.push_back(std::move(row));
  samples_.emplace_back(rows.id, rows.meta.SerializeAsString());
  bytes_ += Bytes(samples_.back());
  ids_.push_back(std::move(rows.id));
}

SstBatch SstBatchWriter::Finish() {
  SstBatch batch;
  if (ids_.empty()) return batch;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw StoreError("cannot create " + dir_.string() + ": " + ec.message());
  DropPages(&previous_maps_fd_);
  char number[16];
  std::snprintf(number, sizeof(number), "%06lld", static_cast<long long>(sequence_++));
  for (auto [cf, rows] : {std::pair{kSamplesCf, &samples_}, std::pair{kMapsCf, &maps_},
                          std::pair{kFeaturesCf, &features_}}) {
    if (rows->empty()) continue;
    std::sort(rows->begin(), rows->end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    const std::string path =
        (dir_ / (prefix_ + "-" + number + "-" + std::string(cf) + ".sst")).string();
    rocksdb::Options options(StoreDbOptions(), StoreColumnFamilyOptions(cf));
    options.env = StagingEnv();
    // invalidate_page_cache false: the default drops the file's pages every 1 MB written
    // (fadvise DONTNEED, which also starts their writeback), so that the writer rank's ingest,
    // which reads the file's properties and index right after, read them back from disk.
    rocksdb::EnvOptions env_options;
    // A map's block (one value of up to a few MB) then goes to write() as it is: with the default
    // 1 MB the file's write buffer grows to 1 MB and every block is copied into it first.
    env_options.writable_file_max_buffer_size = kWriteBufferBytes;
    rocksdb::SstFileWriter writer(env_options, options, nullptr, /*invalidate_page_cache=*/false);
    auto check = [&](const rocksdb::Status& status, const char* what) {
      if (!status.ok()) throw StoreError("SST batch " + path + ": " + what + ": " + status.ToString());
    };
    check(writer.Open(path), "open");
    for (const auto& [key, value] : *rows) check(writer.Put(key, value), "put");
    rocksdb::ExternalSstFileInfo info;
    check(writer.Finish(&info), "finish");
    if (cf == kMapsCf) previous_maps_fd_ = KeepOpen(path);
    batch.files.push_back({std::string(cf), path});
    batch.bytes += info.file_size;
    rows->clear();
  }
  batch.sample_ids = std::move(ids_);
  batch.replaced = std::move(replaced_);
  ids_.clear();
  replaced_.clear();
  bytes_ = 0;
  return batch;
}

}  // namespace textile::store
