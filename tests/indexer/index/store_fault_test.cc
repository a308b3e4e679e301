// Faults on disk under a real textile-index job (real mpirun, real RocksDB): the disk filling up
// mid-job (a file size limit; a small tmpfs when the test may mount one), a corrupted SST file, a
// truncated WAL, a read-only store directory. Each time the job stops with a clear error naming
// the cause (exit 2, no crash), every sample committed before the fault is kept whole, and the
// rerun after the fault is removed completes the catalogue without redoing the kept samples.
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <rocksdb/db.h>
#include <rocksdb/metadata.h>

#include "indexer/store/feature_store.h"
#include "indexer/store/schema.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/index_run.h"
#include "tests/testing/mpi_test_util.h"
#include "tests/testing/raw_rocksdb.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_catalogue.h"

namespace textile::index {
namespace {
namespace fs = std::filesystem;
using testing::IndexRun;
using testing::RunIndex;

constexpr int kSamples = 12;  // 32..64 px: ~75 KB of records each, ~0.9 MB in all

// The samples a store holds, each checked whole (its meta, every map and feature it names).
size_t WholeSamples(const fs::path& db) {
  store::StoreOptions options;
  options.create_if_missing = false;
  auto store = store::FeatureStore::Open(db, options);
  const auto samples = store->ListSamples();
  for (const auto& meta : samples) {
    EXPECT_GT(meta.feature_keys_size(), 0) << meta.id();
    for (const auto& key : meta.map_keys())
      EXPECT_TRUE(store->GetRaw(store::kMapsCf, key)) << meta.id() << ": " << key;
    for (const auto& key : meta.feature_keys())
      EXPECT_TRUE(store->GetRaw(store::kFeaturesCf, key)) << meta.id() << ": " << key;
  }
  return samples.size();
}

// The stopped job's promise: exit 2 with the cause on stderr, no crash, no half sample.
void ExpectStoppedWithCause(const IndexRun& run, const std::string& cause) {
  EXPECT_TRUE(testing::ExitedWith(run.result, 2));
  EXPECT_NE(run.log.find(cause), std::string::npos) << run.log;
  EXPECT_EQ(run.log.find("terminate called"), std::string::npos) << run.log;
  EXPECT_EQ(run.log.find("Assertion"), std::string::npos) << run.log;
}

// The rerun after the fault is removed: the whole catalogue, the kept samples skipped.
void ExpectRerunCompletes(const testing::TestCatalogue& cat, const fs::path& db, size_t kept) {
  const IndexRun rerun = RunIndex(2, cat.manifest, db);
  ASSERT_EQ(rerun.exit_code, 0) << rerun.log;
  EXPECT_EQ(rerun.summary["skipped"].get<size_t>(), kept) << "committed samples were redone";
  EXPECT_EQ(rerun.summary["indexed"].get<size_t>() + kept, cat.ids.size());
  EXPECT_EQ(WholeSamples(db), cat.ids.size());
}

class StoreFault : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir("store_fault");
    catalogue_ = new testing::TestCatalogue(testing::WriteCatalogue(*dir_ / "catalogue", kSamples));
  }
  static void TearDownTestSuite() {
    delete catalogue_;
    delete dir_;
  }
  static testing::TempDir* dir_;
  static testing::TestCatalogue* catalogue_;
};
testing::TempDir* StoreFault::dir_ = nullptr;
testing::TestCatalogue* StoreFault::catalogue_ = nullptr;

// A mount for the length of a test (root only); detached however the test ends.
class ScopedMount {
 public:
  ScopedMount(const fs::path& target, const char* type, const char* source, unsigned long flags,
              const char* data)
      : target_(target) {
    if (::mount(source, target.c_str(), type, flags, data) == 0) {
      mounted_ = true;
    } else {
      error_ = std::strerror(errno);
    }
  }
  ~ScopedMount() { Unmount(); }
  void Unmount() {
    if (mounted_) ::umount2(target_.c_str(), MNT_DETACH);
    mounted_ = false;
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }

 private:
  fs::path target_;
  bool mounted_ = false;
  std::string error_;
};

TEST_F(StoreFault, FileSizeLimitStopsTheJobWithTheCauseAndTheRerunCompletes) {
#ifdef __SANITIZE_THREAD__
  // Under RLIMIT_FSIZE ThreadSanitizer's runtime dies with SIGBUS in its shadow memory before
  // main (in the protobuf descriptors' static initialisation; GCC 12's libtsan): the limit
  // breaks the runtime, not the job. The full-tmpfs case below covers a full disk under TSan.
  GTEST_SKIP() << "ThreadSanitizer's runtime cannot run under a file size limit (SIGBUS)";
#endif
  testing::TempDir work("store_fault_fsize");
  const fs::path db = work / "db";
  // RLIMIT_FSIZE of 300 KB on the ranks: the WAL reaches it after a few samples; write() then
  // fails with EFBIG (textile-index ignores SIGXFSZ), as it fails with ENOSPC on a full disk.
  // Not on mpirun, and over TCP: the PMIx and shared-memory segments are larger files.
  const IndexRun run = testing::RunIndexCommand(
      {TEXTILE_MPIEXEC, "-np", "2", "--oversubscribe", "--mca", "btl", "self,tcp", "prlimit",
       "--fsize=300000", "--", TEXTILE_INDEX_BIN, "--catalogue", catalogue_->manifest.string(),
       "--db", db.string(), "--write-path", "batch"});
  ExpectStoppedWithCause(run, "File too large");
  EXPECT_NE(run.log.find("stopped while indexing: feature store " + db.string()), std::string::npos)
      << run.log;
  const size_t kept = WholeSamples(db);
  EXPECT_GT(kept, 0u) << "the limit should leave room for a few samples";
  EXPECT_LT(kept, catalogue_->ids.size());
  ExpectRerunCompletes(*catalogue_, db, kept);
}

// The first `n` samples of the catalogue, as a manifest of their own beside it.
fs::path FirstSamples(const testing::TestCatalogue& cat, int n, const std::string& name) {
  std::ifstream in(cat.manifest);
  const fs::path manifest = cat.root / name;
  std::ofstream out(manifest);
  std::string line;
  for (int i = 0; i < n && std::getline(in, line); ++i) out << line << "\n";
  return manifest;
}

TEST_F(StoreFault, FullTmpfsStopsTheJobWithTheCauseAndTheRerunCompletes) {
  testing::TempDir work("store_fault_tmpfs");
  const fs::path disk = work / "disk";
  fs::create_directories(disk);
  ScopedMount tmpfs(disk, "tmpfs", "tmpfs", 0, "size=400k");
  if (!tmpfs.mounted())
    GTEST_SKIP() << "cannot mount a 400 KB tmpfs (" << tmpfs.error()
                 << "; needs root): the file size limit test covers a full disk";
  // A first job commits 2 samples; the second, the SST path in batches of 2, fills the disk.
  // Which of its own batches get in before that depends on timing (ingests are gathered for up
  // to 500 ms, and the ingest's MANIFEST write itself fails on a full disk), the first job's
  // samples must be kept whatever the timing.
  constexpr size_t kFirst = 2;
  ASSERT_EQ(RunIndex(2, FirstSamples(*catalogue_, kFirst, "first2.jsonl"), disk / "db",
                     {"--write-path", "sst", "--chunk", "2"})
                .exit_code,
            0);
  const IndexRun run =
      RunIndex(2, catalogue_->manifest, disk / "db", {"--write-path", "sst", "--chunk", "2"});
  ExpectStoppedWithCause(run, "No space left on device");
  // The fault removed: the store moved to a disk with room (copied out of the full tmpfs).
  const fs::path db = work / "db";
  fs::copy(disk / "db", db, fs::copy_options::recursive);
  tmpfs.Unmount();
  const size_t kept = WholeSamples(db);
  EXPECT_GE(kept, kFirst);
  EXPECT_LT(kept, catalogue_->ids.size());
  ExpectRerunCompletes(*catalogue_, db, kept);
}

TEST_F(StoreFault, ReadOnlyStoreIsRefusedWithTheCauseUnchangedAndTheRerunCompletes) {
  testing::TempDir work("store_fault_readonly");
  const fs::path db = work / "db";
  ASSERT_EQ(RunIndex(2, FirstSamples(*catalogue_, 4, "first4.jsonl"), db).exit_code, 0);
  // Read-only: a read-only bind mount as root (root ignores permission bits), else no write bit.
  std::unique_ptr<ScopedMount> bind, readonly;
  std::string cause;
  if (geteuid() == 0) {
    bind = std::make_unique<ScopedMount>(db, nullptr, db.c_str(), MS_BIND, nullptr);
    if (bind->mounted())
      readonly = std::make_unique<ScopedMount>(db, nullptr, db.c_str(),
                                               MS_BIND | MS_REMOUNT | MS_RDONLY, nullptr);
    if (!readonly || !readonly->mounted())
      GTEST_SKIP() << "root, but cannot make a read-only bind mount: "
                   << (bind->mounted() ? readonly->error() : bind->error());
    cause = "Read-only file system";
  } else {
    fs::permissions(db, fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                    fs::perm_options::remove);
    cause = "Permission denied";
  }
  const IndexRun run = RunIndex(2, catalogue_->manifest, db);
  ExpectStoppedWithCause(run, cause);
  EXPECT_NE(run.log.find("not writable"), std::string::npos) << run.log;
  EXPECT_EQ(run.log.find("locked by another process"), std::string::npos) << run.log;
  if (readonly) {
    readonly.reset();  // both mounts of the bind
    bind.reset();
  } else {
    fs::permissions(db, fs::perms::owner_write, fs::perm_options::add);
  }
  EXPECT_EQ(WholeSamples(db), 4u);
  ExpectRerunCompletes(*catalogue_, db, 4);
}

// The live SST files of one column family.
std::vector<fs::path> SstFiles(const fs::path& db, const std::string& cf) {
  testing::RawRocksDb raw(db);
  std::vector<rocksdb::LiveFileMetaData> files;
  raw->GetLiveFilesMetaData(&files);
  std::vector<fs::path> out;
  for (const auto& f : files)
    if (f.column_family_name == cf) out.push_back(db / fs::path(f.name).filename());
  return out;
}

TEST_F(StoreFault, CorruptSstStopsTheJobNamingTheFileAndTheRestoredStoreCompletes) {
  testing::TempDir work("store_fault_sst");
  const fs::path db = work / "db";
  ASSERT_EQ(RunIndex(2, FirstSamples(*catalogue_, 6, "first6.jsonl"), db).exit_code, 0);
  const auto ssts = SstFiles(db, std::string(store::kSamplesCf));
  // One SST per batch (6 samples on 2 ranks: 1-2 batches); the resume check scans them all.
  ASSERT_FALSE(ssts.empty()) << "the samples column family is in SST files";
  const fs::path backup = work / "backup.sst";
  fs::copy_file(ssts[0], backup);
  {  // Flip bytes inside the first data block (it starts at offset 0; the footer is at the end).
    std::fstream f(ssts[0], std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(40);
    const std::string garbage(16, '\x5a');
    f.write(garbage.data(), garbage.size());
  }
  const IndexRun run = RunIndex(2, catalogue_->manifest, db);
  ExpectStoppedWithCause(run, "Corruption");
  EXPECT_NE(run.log.find(ssts[0].filename().string()), std::string::npos) << run.log;
  EXPECT_NE(run.log.find("restore the directory from a backup"), std::string::npos) << run.log;
  // The fault removed: the file restored from the backup.
  fs::copy_file(backup, ssts[0], fs::copy_options::overwrite_existing);
  EXPECT_EQ(WholeSamples(db), 6u);
  ExpectRerunCompletes(*catalogue_, db, 6);
}

TEST_F(StoreFault, TruncatedWalKeepsTheWholeSamplesBeforeTheCutAndTheRerunCompletes) {
  testing::TempDir work("store_fault_wal");
  const fs::path cat = work / "cat", db = work / "db", log = work / "index.log";
  // A job killed (SIGKILL) mid-catalogue leaves its commits in the WAL only (a finishing job
  // flushes the memtables); the WAL is the batch write path's (SST batches are ingested as
  // files). One process takes the samples in order; the kill follows the progress line of the
  // third sample, and the test counts what the kill left (the reader skips FIFOs, so a blocking
  // light file can no longer pin the count).
  fs::copy(catalogue_->root, cat, fs::copy_options::recursive);
  std::string command;
  for (const std::string& arg : {std::string(TEXTILE_INDEX_BIN), std::string("--catalogue"),
                                 (cat / "manifest.jsonl").string(), std::string("--db"),
                                 db.string(), std::string("--progress-interval"),
                                 std::string("0.01"), std::string("--write-path"),
                                 std::string("batch")})
    command += "'" + arg + "' ";
  command = command + "> /dev/null 2> '" + log.string() + "' & pid=$!;" +
            " until grep -q 'textile-index: [3-9]/' '" + log.string() +
            "' 2>/dev/null || ! kill -0 $pid 2>/dev/null; do sleep 0.02; done;" +
            " kill -KILL $pid; wait $pid; exit 0";
  ASSERT_TRUE(testing::ExitedWith(testing::RunShellCommand(command), 0));
  // Opening a store replays its WAL into an SST, so count on a copy and cut the original.
  const fs::path killed = work / "killed";
  fs::copy(db, killed, fs::copy_options::recursive);
  const size_t committed = WholeSamples(killed);
  if (committed == catalogue_->ids.size())
    GTEST_SKIP() << "the job finished before the kill reached it (nothing to tear)";
  ASSERT_GE(committed, 3u);
  // Cut the WAL's last 200 bytes (inside the last sample's batch, ~75 KB), as a crash or a full
  // disk tears a tail.
  fs::path wal;
  for (const auto& entry : fs::directory_iterator(db))
    if (entry.path().extension() == ".log" &&
        (wal.empty() || fs::file_size(entry.path()) > fs::file_size(wal)))
      wal = entry.path();
  ASSERT_FALSE(wal.empty()) << "no WAL in " << db;
  ASSERT_GT(fs::file_size(wal), 10000u) << "the WAL does not hold the samples";
  fs::resize_file(wal, fs::file_size(wal) - 200);
  const size_t kept = WholeSamples(db);
  // The kill may itself have torn a record; the cut then falls in it or in the sample before.
  EXPECT_GE(kept, committed - 1) << "only the torn last sample is lost";
  EXPECT_LE(kept, committed);
  testing::TestCatalogue copy = *catalogue_;
  copy.root = cat;
  copy.manifest = cat / "manifest.jsonl";
  ExpectRerunCompletes(copy, db, kept);
}

}  // namespace
}  // namespace textile::index
