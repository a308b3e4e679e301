#include "indexer/store/feature_store.h"

#include <filesystem>
#include <string>

#include <fcntl.h>
#include <linux/magic.h>
#include <sys/mman.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "indexer/store/map_codec.h"
#include "indexer/store/schema.h"
#include "indexer/store/sst_batch.h"
#include "tests/testing/raw_rocksdb.h"
#include "tests/testing/temp_dir.h"

namespace textile::store {
namespace {
namespace fs = std::filesystem;

// unix_ms is an int64: a float outside its range (converting one is undefined behaviour) or not
// whole makes the record unreadable, its value the cause; whole floats inside it are taken.
TEST(DecodeErrorRecord, AnIntegerFieldOutsideInt64IsRefused) {
  for (const char* value :
       {R"({"sample": "a", "unix_ms": 1.7e22})", R"({"sample": "a", "unix_ms": -1e19})",
        R"({"sample": "a", "unix_ms": 9223372036854775808.0})",
        R"({"sample": "a", "unix_ms": 18446744073709551615})",
        R"({"sample": "a", "unix_ms": 1.5})"}) {
    const ErrorRecord e = DecodeErrorRecord("sample/a", value);
    EXPECT_EQ(e.cause, value);
    EXPECT_EQ(e.unix_ms, 0);
    EXPECT_EQ(e.sample, "");
  }
  const ErrorRecord whole = DecodeErrorRecord("sample/a", R"({"sample": "a", "unix_ms": 1.7e12})");
  EXPECT_EQ(whole.unix_ms, 1700000000000);
  EXPECT_EQ(whole.sample, "a");
  EXPECT_EQ(DecodeErrorRecord("k", R"({"unix_ms": -9223372036854775808})").unix_ms, INT64_MIN);
}

// Each test's store in a directory of its own (parallel ctest, other checkouts' suites).
class FeatureStoreTest : public ::testing::Test {
 protected:
  testing::TempDir tmp_{"store"};
  const fs::path db_ = tmp_ / "db";
};

SampleRecords MakeRecords(const std::string& id, float value, bool with_ring = true) {
  SampleRecords r;
  r.meta.set_id(id);
  r.meta.set_content_hash("hash-" + id);
  r.meta.set_width(4);
  r.meta.set_height(2);
  cv::Mat rgba(2, 4, CV_8UC4, cv::Scalar(10, 20, 30, 255));
  r.maps.push_back(EncodeMap(rgba, "albedo", MapEncoding::kPng));
  r.maps.push_back(EncodeMap(rgba, "normalmap", MapEncoding::kRaw));
  for (const char* method : {"histogram", "ring"}) {
    if (!with_ring && std::string(method) == "ring") continue;
    proto::FeatureVector f;
    f.set_sample_id(id);
    f.set_method(method);
    f.set_data("albedo");
    f.add_values(value);
    f.add_values(value * 2);
    r.features.push_back(f);
  }
  return r;
}

TEST_F(FeatureStoreTest, CommitThenReadBackEveryColumnFamily) {
  const fs::path& dir = db_;
  {
    auto store = FeatureStore::Open(dir);
    store->Commit(MakeRecords("a", 1));
    store->Commit(MakeRecords("b", 3));
  }
  auto store = FeatureStore::Open(dir);
  const auto meta = store->GetSample("a");
  ASSERT_TRUE(meta);
  EXPECT_EQ(meta->content_hash(), "hash-a");
  EXPECT_EQ(meta->feature_keys_size(), 2);
  const auto ring = store->LoadFeatures("ring", "albedo");
  ASSERT_EQ(ring.size(), 2u);
  EXPECT_EQ(ring[0].sample_id(), "a");
  EXPECT_FLOAT_EQ(ring[1].values(1), 6.f);
  EXPECT_TRUE(store->LoadFeatures("ring", "normal").empty());
  const auto albedo = store->GetMap("b", "albedo");
  ASSERT_TRUE(albedo);
  EXPECT_EQ(albedo->encoding(), proto::Map::PNG);
  const cv::Mat rgba = DecodeMap(*albedo);
  EXPECT_EQ(rgba.at<cv::Vec4b>(1, 3), cv::Vec4b(10, 20, 30, 255));
  EXPECT_EQ(DecodeMap(*store->GetMap("b", "normalmap")).at<cv::Vec4b>(0, 0)[2], 30);
  EXPECT_EQ(store->SampleHashes().size(), 2u);
  const auto tables = store->ListFeatureTables();
  ASSERT_EQ(tables.size(), 2u);
  EXPECT_EQ(tables[0], std::make_pair(std::string("histogram"), std::string("albedo")));
  EXPECT_EQ(tables[1], std::make_pair(std::string("ring"), std::string("albedo")));
}

TEST_F(FeatureStoreTest, RecommitRemovesKeysTheNewVersionDoesNotOwn) {
  auto store = FeatureStore::Open(db_);
  store->Commit(MakeRecords("a", 1));
  store->PutError({SampleErrorKey("a"), "a", "read", "old failure", 1, "j"});
  store->Commit(MakeRecords("a", 5, /*with_ring=*/false));
  EXPECT_TRUE(store->LoadFeatures("ring", "albedo").empty());
  ASSERT_EQ(store->LoadFeatures("histogram", "albedo").size(), 1u);
  EXPECT_FLOAT_EQ(store->LoadFeatures("histogram", "albedo")[0].values(0), 5.f);
  EXPECT_TRUE(store->ListErrors().empty());  // success clears the sample's error
}

TEST_F(FeatureStoreTest, DeleteSampleLeavesNoRecordInAnyColumnFamily) {
  auto store = FeatureStore::Open(db_);
  store->Commit(MakeRecords("a", 1));
  store->Commit(MakeRecords("b", 1));
  store->DeleteSample("a");
  EXPECT_FALSE(store->GetSample("a"));
  for (auto cf : {kMapsCf, kFeaturesCf, kSamplesCf})
    for (const auto& [key, value] : store->Scan(cf))
      EXPECT_FALSE(key.starts_with("a/") || key.ends_with("/a") || key == "a") << cf << " " << key;
  EXPECT_EQ(store->Scan(kSamplesCf).size(), 1u);
}

void SetSchemaKey(const fs::path& dir, const std::string& value) {
  ASSERT_TRUE(testing::RawRocksDb(dir)->Put({}, "schema", value).ok());
}

std::string SchemaKey(const FeatureStore& store) { return *store.GetRaw("default", "schema"); }

// The message Open refuses a store with, once its schema key is `schema` ("" if it opens).
std::string RefusalWithSchema(const fs::path& dir, const std::string& schema) {
  if (!testing::RawRocksDb(dir)->Put({}, "schema", schema).ok()) return "cannot write the schema";
  try {
    FeatureStore::Open(dir);
  } catch (const StoreError& e) {
    return e.what();
  }
  return "";
}

TEST_F(FeatureStoreTest, RefusesUnknownSchemaVersion) {
  FeatureStore::Open(db_).reset();
  const std::string refusal =
      RefusalWithSchema(db_, R"({"format":"textile-store","version":99})");
  EXPECT_NE(refusal.find("version 99 is not supported"), std::string::npos) << refusal;
  // The version is a JSON integer exactly: 1.5 is not read as version 1.
  for (const char* schema : {R"({"format":"textile-store","version":1.5})",
                             R"({"format":"textile-store","version":"1"})"}) {
    const std::string unreadable = RefusalWithSchema(db_, schema);
    EXPECT_NE(unreadable.find("unreadable schema key"), std::string::npos) << schema << unreadable;
  }
  EXPECT_EQ(RefusalWithSchema(db_, R"({"format":"textile-store","version":1})"), "");
  for (bool read_only : {false, true}) {
    SetSchemaKey(db_, R"({"format":"textile-store","version":99})");
    try {
      FeatureStore::Open(db_, {.read_only = read_only});
      FAIL() << "opened a version-99 store";
    } catch (const StoreError& e) {
      EXPECT_NE(std::string(e.what()).find("versions 1 to 2"), std::string::npos) << e.what();
    }
  }
}

TEST_F(FeatureStoreTest, NewStoresAreVersionTwo) {
  auto store = FeatureStore::Open(db_);
  EXPECT_EQ(store->schema_version(), 2);
  EXPECT_EQ(store->upgraded_from(), 0);
  EXPECT_EQ(SchemaKey(*store), R"({"format":"textile-store","version":2})");
}

// Schema 1 (FNV-1a content hashes) reads as it is; its next writer upgrades it.
TEST_F(FeatureStoreTest, VersionOneStoresAreReadAndUpgradedByTheirWriter) {
  {
    auto store = FeatureStore::Open(db_);
    store->Commit(MakeRecords("a", 1));
  }
  SetSchemaKey(db_, R"({"format":"textile-store","version":1})");
  {
    auto reader = FeatureStore::Open(db_, {.read_only = true});
    EXPECT_EQ(reader->schema_version(), 1);
    EXPECT_EQ(reader->upgraded_from(), 0);
    EXPECT_EQ(reader->LoadFeatures("ring", "albedo").size(), 1u);
  }
  {
    // A secondary instance (the query server's open) reads it too; it cannot write the upgrade.
    auto follower = FeatureStore::Open(db_, {.secondary_dir = tmp_ / "secondary"});
    EXPECT_EQ(follower->schema_version(), 1);
    EXPECT_EQ(follower->upgraded_from(), 0);
    EXPECT_EQ(follower->LoadFeatures("ring", "albedo").size(), 1u);
  }
  auto writer = FeatureStore::Open(db_);
  EXPECT_EQ(writer->upgraded_from(), 1);
  EXPECT_EQ(writer->schema_version(), 2);
  EXPECT_EQ(SchemaKey(*writer), R"({"format":"textile-store","version":2})");
  EXPECT_TRUE(writer->GetSample("a"));
}

// The SST path (worker ranks write, the store's owner ingests) stores the same bytes as Commit.
TEST_F(FeatureStoreTest, IngestedBatchesHoldWhatCommitWrites) {
  auto committed = FeatureStore::Open(tmp_ / "committed");
  auto ingested = FeatureStore::Open(db_);
  SstBatchWriter writer(StagingDir(db_), "test-r1");
  for (const char* id : {"c", "a", "b"}) {  // out of order: the writer sorts
    committed->Commit(MakeRecords(id, id[0]));
    writer.Add(MakeRecords(id, id[0]), /*replaces=*/false);
  }
  EXPECT_EQ(writer.samples(), 3u);
  EXPECT_GT(writer.bytes(), 0u);
  const SstBatch batch = writer.Finish();
  EXPECT_EQ(writer.samples(), 0u);
  EXPECT_EQ(batch.sample_ids, (std::vector<std::string>{"c", "a", "b"}));
  EXPECT_EQ(batch.files.size(), 3u);  // samples, maps, features
  EXPECT_GT(batch.bytes, 0u);
  ingested->Ingest(batch);
  for (const auto& file : batch.files) EXPECT_FALSE(fs::exists(file.path)) << "moved, not copied";
  for (auto cf : {kSamplesCf, kMapsCf, kFeaturesCf})
    EXPECT_EQ(ingested->Scan(cf), committed->Scan(cf)) << cf;
  EXPECT_TRUE(writer.Finish().empty());  // nothing pending: no files
}

// The pages of `path` in the page cache (mincore of a mapping, which faults none in).
size_t ResidentPages(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  const size_t size = fs::file_size(path), page = size_t(::sysconf(_SC_PAGESIZE));
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0);
  ::close(fd);
  std::vector<unsigned char> resident((size + page - 1) / page);
  ::mincore(map, size, resident.data());
  ::munmap(map, size);
  size_t n = 0;
  for (unsigned char r : resident) n += r & 1;
  return n;
}

// sst_batch.cc: a batch's maps file is dropped from the page cache when the next batch is written
// (after its ingest synced it), so a long job does not fill the cache with maps it never reads.
TEST_F(FeatureStoreTest, AMapsFileLeavesThePageCacheWhenTheNextBatchIsWritten) {
  struct statfs fs_info {};
  ASSERT_EQ(::statfs(tmp_.path().c_str(), &fs_info), 0);
  if (fs_info.f_type == TMPFS_MAGIC) GTEST_SKIP() << "tmpfs keeps its pages";
  auto store = FeatureStore::Open(db_);
  SstBatchWriter writer(StagingDir(db_), "test-r1");
  auto big = [](const std::string& id) {
    SampleRecords r = MakeRecords(id, 1);
    r.maps.push_back(EncodeFloatMap(cv::Mat(256, 256, CV_32FC3, cv::Scalar(0.5, 0.25, 1)), "normal"));
    return r;
  };
  writer.Add(big("a"), false);
  const SstBatch first = writer.Finish();
  std::string maps_file;
  for (const auto& file : first.files)
    if (file.cf == kMapsCf) maps_file = file.path;
  ASSERT_FALSE(maps_file.empty());
  const fs::path kept = tmp_ / "maps-a.sst";  // the same file once the ingest has moved it
  fs::create_hard_link(maps_file, kept);
  EXPECT_GT(ResidentPages(kept), 100u);  // 768 KiB just written
  store->Ingest(first);
  writer.Add(big("b"), false);
  store->Ingest(writer.Finish());
  EXPECT_EQ(ResidentPages(kept), 0u);
  EXPECT_EQ(store->Scan(kMapsCf).size(), 6u);  // both samples' maps, all there
}

// textile-index gathers the batches of several ranks into one ingest: their features files
// overlap (keys method/data/id), and all of them land as Commit would have written them.
TEST_F(FeatureStoreTest, SeveralBatchesFromSeveralWritersIngestTogether) {
  auto committed = FeatureStore::Open(tmp_ / "committed");
  auto ingested = FeatureStore::Open(db_);
  SstBatchWriter r1(StagingDir(db_), "test-r1"), r2(StagingDir(db_), "test-r2");
  for (const char* id : {"a", "b", "c", "d", "e", "f"}) {
    committed->Commit(MakeRecords(id, id[0]));
    (id[0] % 2 ? r1 : r2).Add(MakeRecords(id, id[0]), false);  // r1: a c e, r2: b d f
  }
  std::vector<SstBatch> batches = {r1.Finish(), r2.Finish()};
  for (const char* id : {"g", "h"}) {
    committed->Commit(MakeRecords(id, id[0]));
    (id[0] % 2 ? r1 : r2).Add(MakeRecords(id, id[0]), false);
  }
  batches.push_back(r1.Finish());
  batches.push_back(r2.Finish());
  ASSERT_EQ(batches.size(), 4u);
  ingested->Ingest(batches, {});
  for (const auto& batch : batches)
    for (const auto& file : batch.files) EXPECT_FALSE(fs::exists(file.path)) << file.path;
  for (auto cf : {kSamplesCf, kMapsCf, kFeaturesCf})
    EXPECT_EQ(ingested->Scan(cf), committed->Scan(cf)) << cf;
}

TEST_F(FeatureStoreTest, IngestingSeveralBatchesIsAllOrNothing) {
  auto store = FeatureStore::Open(db_);
  SstBatchWriter writer(StagingDir(db_), "test-r1");
  writer.Add(MakeRecords("a", 1), false);
  SstBatch good = writer.Finish();
  writer.Add(MakeRecords("b", 2), false);
  SstBatch bad = writer.Finish();
  fs::remove(bad.files.back().path);
  try {
    store->Ingest({good, bad}, {});
    FAIL() << "ingested a batch with a missing file";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("ingest 2 samples"), std::string::npos) << e.what();
  }
  for (auto cf : {kSamplesCf, kMapsCf, kFeaturesCf}) EXPECT_TRUE(store->Scan(cf).empty()) << cf;
  store.reset();  // a failed write is a store fault: no writes until it is reopened
  store = FeatureStore::Open(db_);
  store->Ingest(good);  // the good batch's files are still there
  EXPECT_TRUE(store->GetSample("a"));
}

TEST_F(FeatureStoreTest, IngestReplacingASampleRemovesItsStaleKeysAndClearsItsError) {
  auto store = FeatureStore::Open(db_);
  store->Commit(MakeRecords("a", 1));
  store->Commit(MakeRecords("b", 1));
  store->PutError({SampleErrorKey("a"), "a", "read", "old failure", 1, "j"});
  store->PutError({SampleErrorKey("b"), "b", "read", "stays", 1, "j"});
  SstBatchWriter writer(StagingDir(db_), "test-r1");
  writer.Add(MakeRecords("a", 5, /*with_ring=*/false), /*replaces=*/true);
  const SstBatch batch = writer.Finish();
  ASSERT_EQ(batch.replaced.size(), 1u);
  EXPECT_EQ(batch.replaced[0].feature_keys, (std::vector<std::string>{"histogram/albedo/a"}));
  store->Ingest(batch, {"a"});
  const auto ring = store->LoadFeatures("ring", "albedo");
  ASSERT_EQ(ring.size(), 1u);  // b's only
  EXPECT_EQ(ring[0].sample_id(), "b");
  EXPECT_FLOAT_EQ(store->LoadFeatures("histogram", "albedo")[0].values(0), 5.f);
  const auto meta = store->GetSample("a");
  EXPECT_EQ(meta->content_hash(), "hash-a");
  EXPECT_EQ(meta->feature_keys_size(), 1);
  const auto errors = store->ListErrors();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].sample, "b");
}

TEST_F(FeatureStoreTest, AFailedIngestNamesTheBatchAndStoresNothing) {
  auto store = FeatureStore::Open(db_);
  SstBatchWriter writer(StagingDir(db_), "test-r1");
  writer.Add(MakeRecords("a", 1), false);
  SstBatch batch = writer.Finish();
  fs::remove(batch.files.back().path);
  try {
    store->Ingest(batch);
    FAIL() << "ingested a batch with a missing file";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("ingest 1 samples"), std::string::npos) << e.what();
  }
  for (auto cf : {kSamplesCf, kMapsCf, kFeaturesCf}) EXPECT_TRUE(store->Scan(cf).empty()) << cf;
}

TEST_F(FeatureStoreTest, SecondWriterIsRefusedWithAClearMessage) {
  const fs::path& dir = db_;
  auto first = FeatureStore::Open(dir);
  try {
    FeatureStore::Open(dir);
    FAIL() << "two writers";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("locked"), std::string::npos) << e.what();
  }
  first->Commit(MakeRecords("a", 1));
  first->Flush();
  StoreOptions read_only;
  read_only.read_only = true;
  auto reader = FeatureStore::Open(dir, read_only);  // readers need no lock
  EXPECT_TRUE(reader->GetSample("a"));
}

TEST(SampleRecords, SerializeRoundTrips) {
  const SampleRecords r = MakeRecords("x", 7);
  const SampleRecords back = SampleRecords::Parse(r.Serialize());
  EXPECT_EQ(back.meta.id(), "x");
  ASSERT_EQ(back.features.size(), 2u);
  EXPECT_FLOAT_EQ(back.features[1].values(1), 14.f);
  EXPECT_EQ(back.maps[0].data(), r.maps[0].data());
  EXPECT_THROW(SampleRecords::Parse(r.Serialize().substr(0, 20)), std::runtime_error);
}

}  // namespace
}  // namespace textile::store
