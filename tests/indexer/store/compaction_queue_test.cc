#include "indexer/store/compaction_queue.h"

#include <atomic>
#include <filesystem>
#include <map>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <rocksdb/sst_file_writer.h>

#include "indexer/store/feature_store.h"
#include "indexer/store/rocksdb_options.h"
#include "indexer/store/schema.h"
#include "tests/testing/temp_dir.h"

namespace textile::store {
namespace {
namespace fs = std::filesystem;

// `files` SST files of the features column family, each with a key of every one of 8 tables, so
// that each overlaps all others and lands in level 0 (as the index job's batches do).
void IngestOverlappingFiles(FeatureStore* store, const fs::path& dir, int first, int files,
                            std::map<std::string, std::string>* expected) {
  for (int f = first; f < first + files; ++f) {
    const std::string path = (dir / ("batch" + std::to_string(f) + ".sst")).string();
    rocksdb::Options options(StoreDbOptions(), StoreColumnFamilyOptions(kFeaturesCf));
    rocksdb::SstFileWriter writer(rocksdb::EnvOptions(), options);
    ASSERT_TRUE(writer.Open(path).ok());
    for (int table = 0; table < 8; ++table) {
      char key[64];
      std::snprintf(key, sizeof(key), "table%d/normal/s%06d", table, f);
      const std::string value(300 + f, static_cast<char>('a' + (f + table) % 26));
      ASSERT_TRUE(writer.Put(key, value).ok());
      (*expected)[key] = value;
    }
    ASSERT_TRUE(writer.Finish().ok());
    store->IngestExternalFiles(kFeaturesCf, {path});
  }
}

// RocksDB hands the store's compactions to the queue; another thread (a worker rank in
// textile-index) takes each and runs it with RunCompaction, or gives it back (a failure there),
// and the store is compacted with every record intact. After Close() RocksDB runs them itself.
TEST(CompactionQueue, CompactionsRunElsewhereOrFallBackAndKeepEveryRecord) {
  testing::TempDir tmp("compaction_queue");
  auto queue = std::make_shared<CompactionQueue>();
  StoreOptions options;
  options.compaction_service = queue;
  auto store = FeatureStore::Open(tmp / "db", options);
  fs::create_directories(tmp / "in");

  std::atomic<bool> quit{false};
  int taken = 0;
  std::thread other([&] {
    while (!quit) {
      auto job = queue->Take();
      if (!job) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      // Every third job "fails over there": it runs in the store's process instead.
      if (++taken % 3 == 0) {
        queue->Complete(job->id, std::nullopt);
      } else {
        const fs::path out = tmp / ("out" + std::to_string(job->id));
        queue->Complete(job->id, RunCompaction(tmp / "db", out, job->input));
      }
    }
  });
  std::map<std::string, std::string> expected;
  IngestOverlappingFiles(store.get(), tmp / "in", 0, 100, &expected);
  store->WaitForCompactions();
  EXPECT_GE(queue->remote(), 1);
  EXPECT_LT(store->Level0Files(kFeaturesCf), 32) << "compacted";

  queue->Close();
  quit = true;
  other.join();
  const int64_t remote = queue->remote();
  IngestOverlappingFiles(store.get(), tmp / "in", 100, 40, &expected);
  store->WaitForCompactions();
  EXPECT_EQ(queue->remote(), remote) << "after Close every compaction is the store's";
  EXPECT_LT(store->Level0Files(kFeaturesCf), 32);

  const auto rows = store->Scan(kFeaturesCf);
  ASSERT_EQ(rows.size(), expected.size());
  for (const auto& [key, value] : rows) EXPECT_EQ(value, expected.at(key)) << key;
  store.reset();
  store = FeatureStore::Open(tmp / "db");  // reopens without the queue
  EXPECT_EQ(store->Scan(kFeaturesCf).size(), expected.size());
}

// A failed compaction over there: RunCompaction names the store and RocksDB's cause.
TEST(CompactionQueue, RunCompactionOfGarbageInputIsAStoreError) {
  testing::TempDir tmp("compaction_garbage");
  FeatureStore::Open(tmp / "db").reset();
  try {
    RunCompaction(tmp / "db", tmp / "out", "not a compaction input");
    FAIL() << "no error";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find((tmp / "db").string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace textile::store
