// End-to-end tests of textile-index: real mpirun, real RocksDB on disk, catalogues written here.
#include <dirent.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "indexer/store/feature_store.h"
#include "indexer/store/map_codec.h"
#include "indexer/store/schema.h"
#include "indexer/store/sst_batch.h"
#include "indexer/store/surface_records.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/mpi_test_util.h"
#include "tests/testing/raw_rocksdb.h"
#include "tests/testing/index_run.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_catalogue.h"

namespace textile::index {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// Every test's own directory (testing::TempDir: unique, kept when the test fails); the paths
// stay valid until the process exits, which is after every test of it.
fs::path TempDir(const std::string& name) {
  static std::vector<std::unique_ptr<testing::TempDir>> dirs;
  dirs.push_back(std::make_unique<testing::TempDir>("index_" + name));
  return dirs.back()->path();
}

using testing::IndexCommand;
using testing::IndexRun;
using testing::RunIndex;

std::unique_ptr<store::FeatureStore> OpenStore(const fs::path& db) {
  store::StoreOptions options;
  options.create_if_missing = false;
  return store::FeatureStore::Open(db, options);
}

// Every record of a store but the fields that name the job or the time.
std::map<std::string, std::string> Snapshot(const fs::path& db) {
  auto s = OpenStore(db);
  std::map<std::string, std::string> out;
  for (const auto& meta : s->ListSamples()) out["samples/" + meta.id()] = meta.content_hash();
  for (auto cf : {store::kMapsCf, store::kFeaturesCf})
    for (const auto& [key, value] : s->Scan(cf)) out[std::string(cf) + "/" + key] = value;
  return out;
}

class IndexJob : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Per process: ctest -j runs the tests of this suite in parallel processes.
    catalogue_ = new testing::TestCatalogue(testing::WriteCatalogue(TempDir("catalogue"), 12));
  }
  static void TearDownTestSuite() {
    delete catalogue_;
    catalogue_ = nullptr;
  }
  // A copy of the catalogue that the test may edit, in its own directory (cat/), indexed once
  // with 2 ranks into db/.
  static void IndexEditableCopy(const std::string& name, fs::path* cat, fs::path* db) {
    const fs::path work = TempDir(name);
    *cat = work / "cat";
    *db = work / "db";
    fs::copy(catalogue_->root, *cat, fs::copy_options::recursive);
    ASSERT_EQ(RunIndex(2, *cat / "manifest.jsonl", *db).exit_code, 0);
  }
  static testing::TestCatalogue* catalogue_;
};
testing::TestCatalogue* IndexJob::catalogue_ = nullptr;

TEST(IndexCli, HelpNamesTheOptions) {
  const auto r = testing::RunCommand({TEXTILE_INDEX_BIN, "--help"});
  EXPECT_TRUE(testing::ExitedWith(r, 0));
  for (const char* option : {"--catalogue", "--db", "--mpi-fft-threshold", "--force", "--prune",
                             "--allow-outside-root", "--summary"})
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
}

TEST_F(IndexJob, TwoRanksStoreEverySampleOnceWithMapsAndFeatures) {
  const fs::path db = TempDir("two_ranks") / "db";
  const IndexRun run = RunIndex(2, catalogue_->manifest, db);
  ASSERT_EQ(run.exit_code, 0) << run.log;
  EXPECT_EQ(run.summary["indexed"], 12);
  EXPECT_EQ(run.summary["failed"], 0);
  EXPECT_EQ(run.summary["ranks"], 2);
  auto s = OpenStore(db);
  const auto samples = s->ListSamples();
  ASSERT_EQ(samples.size(), 12u);
  for (const auto& meta : samples) {
    EXPECT_EQ(meta.content_hash().rfind("xxh3:", 0), 0u);
    EXPECT_EQ(meta.lights_size(), 4);
    EXPECT_TRUE(meta.has_geometry());
    EXPECT_GT(meta.quality().pixels(), 0);
    EXPECT_GT(meta.feature_keys_size(), 0);
    const auto normalmap = s->GetMap(meta.id(), "normalmap");
    ASSERT_TRUE(normalmap);
    const cv::Mat rgba = store::DecodeMap(*normalmap);
    EXPECT_EQ(rgba.cols, meta.width());
    EXPECT_GT(normalmap->height_scale(), 0.f);
    ASSERT_TRUE(s->GetMap(meta.id(), "albedo"));
  }
  // Every (method, data) table has one vector per sample.
  const auto& keys = samples[0].feature_keys();
  for (const auto& key : keys) {
    const auto slash = key.find('/');
    const std::string method = key.substr(0, slash);
    const std::string data = key.substr(slash + 1, key.find('/', slash + 1) - slash - 1);
    EXPECT_EQ(s->LoadFeatures(method, data).size(), 12u) << key;
  }
  EXPECT_TRUE(s->ListErrors().empty());
  const auto last = s->GetJob("last");
  ASSERT_TRUE(last);
  EXPECT_EQ(json::parse(*s->GetJob(*last))["state"], "complete");
}

TEST_F(IndexJob, RerunSkipsUnchangedReindexesEditedAndForceReindexesAll) {
  fs::path cat, db;
  ASSERT_NO_FATAL_FAILURE(IndexEditableCopy("resume", &cat, &db));
  const std::string before = OpenStore(db)->GetSample("s003")->content_hash();

  IndexRun run = RunIndex(2, cat / "manifest.jsonl", db);
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_EQ(run.summary["indexed"], 0);
  EXPECT_EQ(run.summary["skipped"], 12);

  testing::WriteSample(cat / "samples" / "s003", 40, 40, 99);  // an edited capture
  run = RunIndex(2, cat / "manifest.jsonl", db);
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_EQ(run.summary["indexed"], 1);
  EXPECT_EQ(run.summary["skipped"], 11);
  const auto meta = OpenStore(db)->GetSample("s003");
  EXPECT_NE(meta->content_hash(), before);
  EXPECT_EQ(meta->width(), 40);

  run = RunIndex(1, cat / "manifest.jsonl", db, {"--force"});
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_EQ(run.summary["indexed"], 12);

  // Options that change the output are part of the hash.
  run = RunIndex(2, cat / "manifest.jsonl", db, {"--integrator", "dct"});
  EXPECT_EQ(run.summary["indexed"], 12);
}

TEST_F(IndexJob, PruneRemovesEveryRecordOfSamplesNoLongerInTheCatalogue) {
  const fs::path work = TempDir("prune");
  const fs::path db = work / "db";
  ASSERT_EQ(RunIndex(2, catalogue_->manifest, db).exit_code, 0);
  // A manifest without s000 and s001, in the same directory so paths resolve.
  const fs::path manifest = catalogue_->root / "manifest_pruned.jsonl";
  {
    std::ifstream in(catalogue_->manifest);
    std::ofstream out(manifest);
    std::string line;
    while (std::getline(in, line))
      if (line.find("\"s000\"") == std::string::npos && line.find("\"s001\"") == std::string::npos)
        out << line << "\n";
  }
  IndexRun run = RunIndex(2, manifest, db);
  EXPECT_EQ(OpenStore(db)->ListSamples().size(), 12u);  // without --prune nothing is removed
  run = RunIndex(2, manifest, db, {"--prune"});
  ASSERT_EQ(run.exit_code, 0) << run.log;
  EXPECT_EQ(run.summary["pruned"], 2);
  for (const auto& [key, value] : Snapshot(db)) {
    EXPECT_EQ(key.find("s000"), std::string::npos) << key;
    EXPECT_EQ(key.find("s001"), std::string::npos) << key;
  }
  EXPECT_EQ(OpenStore(db)->ListSamples().size(), 10u);
}

TEST_F(IndexJob, BadSamplesAreRecordedWithTheirCauseAndTheJobGoesOn) {
  fs::path cat, db;
  ASSERT_NO_FATAL_FAILURE(IndexEditableCopy("bad", &cat, &db));
  const auto good_before = Snapshot(db);

  testing::WriteSample(cat / "bad" / "corrupt", 32, 32, 1);
  std::ofstream(cat / "bad" / "corrupt" / "img1.png", std::ios::trunc) << "not a png";
  testing::WriteSample(cat / "bad" / "lights", 32, 32, 2);
  std::ofstream(cat / "bad" / "lights" / "light_directions.txt", std::ios::trunc)
      << "0 0 1\n0.5 0 0.866\n0 0.5 0.866\n";  // 3 lights for 4 images
  // s005 edited into a corrupt capture: its stored version must survive.
  std::ofstream(cat / "samples" / "s005" / "img0.png", std::ios::trunc) << "truncated";
  {
    std::ofstream m(cat / "manifest.jsonl", std::ios::app);
    m << R"({"id": "corrupt", "path": "bad/corrupt"})" << "\n"
      << R"({"id": "missing", "path": "bad/does_not_exist"})" << "\n"
      << R"({"id": "lights", "path": "bad/lights"})" << "\n"
      << R"({"id": "escape", "path": "../../etc"})" << "\n"
      << R"({"id": "s002", "path": "samples/s003"})" << "\n"
      << "{not json\n"
      << R"({"id": "bomb", "path": "bad/bomb.png"})" << "\n"
      << R"({"id": "n", "path": "x", "n": 9999999999e99999997777775555})" << "\n";
  }
  // 141 bytes whose header declares 20000 x 20000 (tests/fuzz/image_bombs.py)
  fs::copy_file(
      fs::path(TEXTILE_SOURCE_DIR) / "tests/fuzz/corpus/sample_image/grey_20000_header.png",
      cat / "bad" / "bomb.png");
  const IndexRun run = RunIndex(2, cat / "manifest.jsonl", db);
  EXPECT_TRUE(testing::ExitedWith(run.result, 1));
  EXPECT_EQ(run.summary["skipped"], 11);
  EXPECT_EQ(run.summary["failed"], 5);  // corrupt, missing, lights, s005, bomb
  EXPECT_EQ(run.summary["manifest_errors"], 4);  // escape, duplicate, malformed, number

  auto s = OpenStore(db);
  std::map<std::string, store::ErrorRecord> errors;
  for (const auto& e : s->ListErrors()) errors[e.key] = e;
  ASSERT_EQ(errors.size(), 9u);
  EXPECT_NE(errors["sample/corrupt"].cause.find("img1.png"), std::string::npos)
      << errors["sample/corrupt"].cause;
  EXPECT_NE(errors["sample/missing"].cause.find("missing"), std::string::npos);
  EXPECT_NE(errors["sample/lights"].cause.find("light"), std::string::npos)
      << errors["sample/lights"].cause;
  EXPECT_NE(errors["sample/escape"].cause.find("escapes the catalogue root"), std::string::npos);
  EXPECT_GT(errors["sample/s005"].unix_ms, 0);
  EXPECT_EQ(errors["manifest/00000017"].sample, "s002");
  EXPECT_NE(errors["manifest/00000017"].cause.find("duplicate"), std::string::npos);
  EXPECT_TRUE(errors.count("manifest/00000018"));
  EXPECT_NE(errors["sample/bomb"].cause.find("bomb.png declares 20000 x 20000 PNG"),
            std::string::npos)
      << errors["sample/bomb"].cause;
  EXPECT_NE(errors["sample/bomb"].cause.find("--max-image-pixels"), std::string::npos);
  EXPECT_NE(errors["manifest/00000020"].cause.find("number overflow"), std::string::npos)
      << errors["manifest/00000020"].cause;
  s.reset();
  EXPECT_EQ(Snapshot(db), good_before);  // nothing already stored is lost
}

TEST_F(IndexJob, MpiFftPathStoresWhatTheSerialPathStores) {
  const fs::path work = TempDir("mpi_fft");
  const fs::path serial = work / "serial", distributed = work / "distributed";
  ASSERT_EQ(RunIndex(2, catalogue_->manifest, serial).exit_code, 0);
  const IndexRun run = RunIndex(2, catalogue_->manifest, distributed, {"--mpi-fft-threshold", "2000"});
  ASSERT_EQ(run.exit_code, 0) << run.log;
  const int big = run.summary["deferred_to_mpi_fft"];
  EXPECT_GE(big, 4);   // 48x48 and up
  EXPECT_LT(big, 12);  // 32x32 and 40x40 stay serial
  auto a = OpenStore(serial), b = OpenStore(distributed);
  for (const auto& meta : a->ListSamples()) {
    const auto other = b->GetSample(meta.id());
    ASSERT_TRUE(other);
    EXPECT_EQ(other->quality().pixels(), meta.quality().pixels());
    EXPECT_NEAR(other->quality().rms_residual(), meta.quality().rms_residual(), 1e-9);
    const cv::Mat na = store::DecodeMap(*a->GetMap(meta.id(), "normalmap"));
    const cv::Mat nb = store::DecodeMap(*b->GetMap(meta.id(), "normalmap"));
    EXPECT_LE(cv::norm(na, nb, cv::NORM_INF), 1.0) << meta.id();  // 8-bit height: one step at most
    EXPECT_NEAR(a->GetMap(meta.id(), "normalmap")->height_scale(),
                b->GetMap(meta.id(), "normalmap")->height_scale(), 1e-4);
  }
  // Features come from albedo, normals and gradients, which the slab solve reproduces exactly.
  for (const auto& [key, value] : a->Scan(store::kFeaturesCf)) {
    const auto slash = key.rfind('/');
    const auto first = key.find('/');
    const auto f = b->GetFeature(key.substr(0, first), key.substr(first + 1, slash - first - 1),
                                 key.substr(slash + 1));
    ASSERT_TRUE(f) << key;
    proto::FeatureVector fa;
    fa.ParseFromString(value);
    ASSERT_EQ(fa.values_size(), f->values_size());
    for (int i = 0; i < fa.values_size(); ++i)
      EXPECT_NEAR(fa.values(i), f->values(i), 1e-5 * (1 + std::abs(fa.values(i)))) << key;
  }
}

TEST_F(IndexJob, EightOversubscribedRanksIndexEachSampleOnce) {
  const fs::path db = TempDir("eight") / "db";
  const IndexRun run = RunIndex(8, catalogue_->manifest, db);
  ASSERT_EQ(run.exit_code, 0) << run.log;
  EXPECT_EQ(run.summary["indexed"], 12);
  EXPECT_EQ(OpenStore(db)->ListSamples().size(), 12u);
}

TEST_F(IndexJob, ProgressOnStderrAndSummaryFileWithStageTimings) {
  const fs::path work = TempDir("summary");
  const IndexRun run = RunIndex(2, catalogue_->manifest, work / "db",
                                {"--summary", (work / "summary.json").string()});
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_NE(run.log.find("12/12 samples"), std::string::npos) << run.log;
  EXPECT_NE(run.log.find("samples/s"), std::string::npos);
  EXPECT_NE(run.log.find("ETA"), std::string::npos);
  std::ifstream in(work / "summary.json");
  const json file = json::parse(in);
  EXPECT_EQ(file["indexed"], run.summary["indexed"]);
  for (const char* stage :
       {"hash", "read", "decode", "solve", "integrate", "features", "maps", "store"})
    EXPECT_GT(file["stages"][stage]["total_ms"].get<double>(), 0.0) << stage;
  EXPECT_TRUE(file["failures"].is_array());
}

TEST_F(IndexJob, LockedStoreIsAFatalErrorWithAClearMessage) {
  const fs::path db = TempDir("locked") / "db";
  auto holder = store::FeatureStore::Open(db);
  const IndexRun run = RunIndex(2, catalogue_->manifest, db);
  EXPECT_TRUE(testing::ExitedWith(run.result, 2));
  EXPECT_NE(run.log.find("locked"), std::string::npos) << run.log;
}

// The two write paths store the same bytes: the features column family (and the maps) byte for
// byte, the samples up to the job and the time.
TEST_F(IndexJob, BatchAndSstWritePathsStoreTheSameRecords) {
  const fs::path work = TempDir("write_paths");
  const IndexRun batch = RunIndex(2, catalogue_->manifest, work / "batch", {"--write-path", "batch"});
  const IndexRun sst =
      RunIndex(2, catalogue_->manifest, work / "sst", {"--write-path", "sst", "--chunk", "3"});
  ASSERT_EQ(batch.exit_code, 0) << batch.log;
  ASSERT_EQ(sst.exit_code, 0) << sst.log;
  EXPECT_EQ(batch.summary["write_path"], "batch");
  EXPECT_EQ(sst.summary["write_path"], "sst");
  EXPECT_GE(sst.summary["sst_batches"].get<int>(), 2);
  EXPECT_EQ(batch.summary["sst_batches"], 0);
  auto a = OpenStore(work / "batch"), b = OpenStore(work / "sst");
  const auto features = a->Scan(store::kFeaturesCf);
  EXPECT_EQ(features.size(), 12u * a->ListSamples()[0].feature_keys_size());
  EXPECT_TRUE(features == b->Scan(store::kFeaturesCf)) << "features column family differs";
  EXPECT_TRUE(a->Scan(store::kMapsCf) == b->Scan(store::kMapsCf));
  a.reset();
  b.reset();
  EXPECT_EQ(Snapshot(work / "batch"), Snapshot(work / "sst"));
  EXPECT_FALSE(fs::exists(store::StagingDir(work / "sst")) &&
               !fs::is_empty(store::StagingDir(work / "sst")))
      << "every staged batch was ingested";
}

// The store's compactions on the worker rank (--compactions workers, the default on the SST
// path with workers; remote_compaction.h) leave the same records as RocksDB's own on rank 0 and
// as the single writer. 40 one-sample batches put 40 files in the features' level 0, past the
// 32 that start a compaction (rocksdb_options.cc).
TEST_F(IndexJob, CompactionsOnWorkersStoreTheSameRecords) {
  const fs::path work = TempDir("remote_compaction");
  const fs::path manifest = work / "forty.jsonl";
  {
    std::ifstream in(catalogue_->manifest);
    std::vector<nlohmann::json> entries;
    for (std::string line; std::getline(in, line);) entries.push_back(nlohmann::json::parse(line));
    std::ofstream out(manifest);
    for (int i = 0; i < 40; ++i) {
      nlohmann::json entry = entries[i % entries.size()];
      entry["id"] = "copy" + std::to_string(100 + i);
      entry["path"] = (catalogue_->root / entry["path"].get<std::string>()).string();
      out << entry.dump() << "\n";
    }
  }
  const IndexRun batch =
      RunIndex(2, manifest, work / "batch", {"--write-path", "batch", "--allow-outside-root"});
  const std::vector<std::string> sst = {"--write-path", "sst", "--chunk", "1", "--prefetch", "1",
                                        "--allow-outside-root"};
  auto with = [&](std::string where) {
    std::vector<std::string> args = sst;
    args.insert(args.end(), {"--compactions", where});
    return args;
  };
  const IndexRun workers = RunIndex(2, manifest, work / "workers", with("workers"));
  const IndexRun writer = RunIndex(2, manifest, work / "writer", with("writer"));
  ASSERT_EQ(batch.exit_code, 0) << batch.log;
  ASSERT_EQ(workers.exit_code, 0) << workers.log;
  ASSERT_EQ(writer.exit_code, 0) << writer.log;
  EXPECT_GE(workers.summary["sst_batches"].get<int>(), 40);
  EXPECT_GE(workers.summary["compactions_on_workers"].get<int>(), 1) << workers.log;
  EXPECT_EQ(writer.summary["compactions_on_workers"], 0);
  auto a = OpenStore(work / "batch"), b = OpenStore(work / "workers"), c = OpenStore(work / "writer");
  const auto features = a->Scan(store::kFeaturesCf);
  EXPECT_EQ(features.size(), 40u * a->ListSamples()[0].feature_keys_size());
  EXPECT_TRUE(features == b->Scan(store::kFeaturesCf)) << "features differ after remote compaction";
  EXPECT_TRUE(features == c->Scan(store::kFeaturesCf));
  EXPECT_LT(b->Level0Files(store::kFeaturesCf), 40) << "the features were compacted";
  b.reset();
  EXPECT_FALSE(fs::exists(store::StagingDir(work / "workers"))) << "staging/ removed at the end";
}

// --write-path auto: the SST path from 2 samples on, whatever the ranks; the single writer for a
// one-sample job (docs/indexing.md, "Write paths").
TEST_F(IndexJob, AutoWritePathIsSstFromTwoSamplesBatchForOne) {
  const fs::path work = TempDir("auto_path");
  const IndexRun many = RunIndex(1, catalogue_->manifest, work / "many");
  ASSERT_EQ(many.exit_code, 0) << many.log;
  EXPECT_EQ(many.summary["write_path"], "sst");
  EXPECT_GE(many.summary["sst_batches"].get<int>(), 1);
  const fs::path one = work / "one.jsonl";
  {
    std::ifstream in(catalogue_->manifest);
    std::string first;
    std::getline(in, first);
    nlohmann::json entry = nlohmann::json::parse(first);
    entry["path"] = (catalogue_->root / entry["path"].get<std::string>()).string();
    std::ofstream(one) << entry.dump() << "\n";
  }
  const IndexRun single = RunIndex(2, one, work / "one", {"--root", catalogue_->root.string()});
  ASSERT_EQ(single.exit_code, 0) << single.log;
  EXPECT_EQ(single.summary["write_path"], "batch");
  EXPECT_EQ(single.summary["indexed"], 1);
  EXPECT_EQ(single.summary["sst_batches"], 0);
}

// A store of schema version 1 (FNV-1a hashes) is upgraded and fully re-indexed, one of an unknown
// version refused, both with a message naming the version.
TEST_F(IndexJob, VersionOneStoreIsUpgradedAndReindexedUnknownVersionRefused) {
  const fs::path db = TempDir("schema") / "db";
  ASSERT_EQ(RunIndex(2, catalogue_->manifest, db).exit_code, 0);
  auto set_version = [&](int version) {
    ASSERT_TRUE(testing::RawRocksDb(db)
                    ->Put({}, "schema",
                          R"({"format":"textile-store","version":)" + std::to_string(version) + "}")
                    .ok());
  };
  set_version(1);
  IndexRun run = RunIndex(2, catalogue_->manifest, db);
  ASSERT_EQ(run.exit_code, 0) << run.log;
  EXPECT_NE(run.log.find("had schema version 1"), std::string::npos) << run.log;
  EXPECT_EQ(run.summary["indexed"], 12);  // the same files, but hashes of v1 never match
  EXPECT_EQ(run.summary["upgraded_from_schema"], 1);
  EXPECT_EQ(run.summary["schema_version"], 2);
  EXPECT_EQ(RunIndex(2, catalogue_->manifest, db).summary["skipped"], 12);

  set_version(3);
  run = RunIndex(2, catalogue_->manifest, db);
  EXPECT_TRUE(testing::ExitedWith(run.result, 2));
  EXPECT_NE(run.log.find("version 3 is not supported"), std::string::npos) << run.log;
}

// --- Crash safety -------------------------------------------------------------------------------

// The pids of mpirun's rank processes, by MPI rank (Open MPI exports OMPI_COMM_WORLD_RANK).
std::map<int, pid_t> RankPids(pid_t mpirun) {
  std::map<int, pid_t> out;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string pid, comm, state;
    pid_t ppid = 0;
    if (!(stat >> pid >> comm >> state >> ppid) || ppid != mpirun) continue;
    std::ifstream environ(entry.path() / "environ");
    std::string var;
    while (std::getline(environ, var, '\0'))
      if (var.rfind("OMPI_COMM_WORLD_RANK=", 0) == 0)
        out[std::stoi(var.substr(21))] = static_cast<pid_t>(std::stoi(name));
  }
  return out;
}

constexpr int kCrashSamples = 500;

// Both write paths: one WriteBatch per sample on rank 0, or SST batches from every rank ingested
// by rank 0 (--chunk 4: ~125 batches, so kills land between and during ingests and the
// compactions that the worker runs for rank 0: one per 32 batches).
class IndexCrash : public ::testing::TestWithParam<std::string> {};

TEST_P(IndexCrash, SigkilledRanksLeaveAStoreThatARerunCompletesExactly) {
  const std::vector<std::string> path = {"--write-path", GetParam(), "--chunk", "4"};
  const fs::path work = TempDir("crash_" + GetParam());
  const auto cat = testing::WriteCatalogue(work / "cat", kCrashSamples);
  const fs::path clean = work / "clean", crashed = work / "crashed";
  const IndexRun clean_run = RunIndex(2, cat.manifest, clean, {"--write-path", "batch"});
  ASSERT_EQ(clean_run.exit_code, 0);

  // Fresh kill points every run; the seed is printed so a failure can be replayed.
  const unsigned seed = std::random_device{}();
  std::printf("kill schedule seed %u\n", seed);
  ::testing::Test::RecordProperty("kill_seed", std::to_string(seed));
  std::mt19937 rng(seed);
  int killed_mid_run = 0;
  size_t stored_before = 0;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const fs::path log = work / ("killed" + std::to_string(attempt) + ".log");
    std::string command = "exec";
    std::vector<std::string> extra = path;
    extra.insert(extra.end(), {"--progress-interval", "0.02"});
    for (const std::string& arg : IndexCommand(2, cat.manifest, crashed, extra))
      command += " " + arg;
    command += " >/dev/null 2>" + log.string();
    const pid_t mpirun = fork();
    if (mpirun == 0) {
      execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    // Kill a rank (the writer rank 0 first, then a worker, then either) once rank 0 reports a
    // random number of further samples done: inside the indexing, not before or after it.
    // Each kill lands after 10-25% more of the catalogue, leaving work for the next run.
    std::uniform_int_distribution<int> more(kCrashSamples / 10, kCrashSamples / 4);
    const int target = std::min(static_cast<int>(stored_before) + more(rng), kCrashSamples - 100);
    // At most 2 minutes: a sanitizer build (TSan runs 5-15x slower) starts and reports late.
    int reported = 0;
    for (int i = 0; i < 40000 && reported < target; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(3));
      std::ifstream in(log, std::ios::ate);
      const std::streamoff size = in.tellg();
      if (size <= 0) continue;
      in.seekg(std::max<std::streamoff>(0, size - 300));
      const std::string tail((std::istreambuf_iterator<char>(in)), {});
      const auto at = tail.rfind("textile-index: ");
      if (at != std::string::npos) reported = std::atoi(tail.c_str() + at + 15);
    }
    const auto ranks = RankPids(mpirun);
    const int victim = attempt < 2 ? attempt : static_cast<int>(rng() % 2);
    ASSERT_TRUE(ranks.count(victim)) << "rank " << victim << " not found";
    kill(ranks.at(victim), SIGKILL);
    int status = 0;
    waitpid(mpirun, &status, 0);
    if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) ++killed_mid_run;
    // The killed job's store opens (no stale LOCK) and never shrinks.
    auto s = store::FeatureStore::Open(crashed);
    const size_t stored = s->ListSamples().size();
    EXPECT_GE(stored, stored_before);
    std::printf("kill %d: rank %d at %d samples reported done; %zu of %d stored\n", attempt,
                victim, reported, stored, kCrashSamples);
    stored_before = stored;
    // Only whole samples: every stored sample has all its records.
    std::set<std::string> feature_keys;
    for (const auto& [key, value] : s->Scan(store::kFeaturesCf)) feature_keys.insert(key);
    for (const auto& meta : s->ListSamples()) {
      ASSERT_GT(meta.feature_keys_size(), 0);
      for (const auto& key : meta.feature_keys()) ASSERT_TRUE(feature_keys.count(key)) << key;
      ASSERT_TRUE(s->GetMap(meta.id(), "albedo")) << meta.id();
      ASSERT_TRUE(s->GetMap(meta.id(), "normalmap")) << meta.id();
    }
  }
  EXPECT_GE(killed_mid_run, 2) << "the kills should land while the job runs";
  const IndexRun rerun = RunIndex(2, cat.manifest, crashed, path);
  ASSERT_EQ(rerun.exit_code, 0) << rerun.log;
  EXPECT_EQ(rerun.summary["indexed"].get<int>() + rerun.summary["skipped"].get<int>(), kCrashSamples);
  EXPECT_GT(rerun.summary["skipped"].get<int>(), 0) << "the killed runs committed nothing?";
  // The killed jobs are marked interrupted, the last one complete.
  {
    auto s = OpenStore(crashed);
    int interrupted = 0;
    for (const auto& [key, value] : s->Scan(store::kJobsCf))
      if (key != "last") interrupted += json::parse(value)["state"] == "interrupted";
    EXPECT_EQ(interrupted, 3);
    EXPECT_EQ(json::parse(*s->GetJob(*s->GetJob("last")))["state"], "complete");
  }
  // Sample for sample and byte for byte: the same store as the clean run.
  const auto a = Snapshot(clean), b = Snapshot(crashed);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b);
  size_t features = 0;
  for (const auto& [key, value] : b) features += key.rfind("features/", 0) == 0;
  // Per sample: 1 meta + its maps (GPU maps, mask and float maps) + its features.
  const size_t maps = store::GpuMapKinds().size() + store::SourceMapKinds(true).size();
  EXPECT_EQ(features, a.size() - kCrashSamples * (1 + maps));
}

INSTANTIATE_TEST_SUITE_P(WritePaths, IndexCrash, ::testing::Values("batch", "sst"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace textile::index
