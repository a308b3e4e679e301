// textile-store on a real store: textile-index (mpirun, 2 ranks) indexes a small catalogue, then
// export must equal textile-reconstruct file for file, verify must name a corrupted record's
// sample, and a store without float maps must be refused naming what it lacks.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "indexer/store/feature_store.h"
#include "indexer/store/map_codec.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/mpi_test_util.h"
#include "tests/testing/raw_rocksdb.h"
#include "tests/testing/read_file.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_catalogue.h"

namespace textile {
namespace {
namespace fs = std::filesystem;
using Args = std::vector<std::string>;

std::string Bin(const std::string& tool) { return std::string(TEXTILE_BINARY_DIR) + "/bin/" + tool; }

// Every difference between two directories' files (names and bytes); empty when equal.
std::string Differences(const fs::path& a, const fs::path& b, const std::set<std::string>& skip = {}) {
  std::set<std::string> names;
  for (const fs::path& dir : {a, b})
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  std::string out;
  for (const auto& name : names) {
    if (skip.count(name)) continue;
    if (!fs::exists(a / name) || !fs::exists(b / name))
      out += name + " only in " + (fs::exists(a / name) ? a : b).string() + "\n";
    else if (fs::is_directory(a / name) != fs::is_directory(b / name))
      out += name + " is a directory in one of them only\n";
    else if (!fs::is_directory(a / name) &&
             testing::ReadFile(a / name) != testing::ReadFile(b / name))
      out += name + " differs\n";
  }
  return out;
}

size_t Files(const fs::path& dir) {
  return std::distance(fs::directory_iterator(dir), fs::directory_iterator());
}

class TextileStore : public ::testing::Test {
 protected:
  // One catalogue (three photometric samples and a plain image) indexed once for the suite.
  static void SetUpTestSuite() {
    tmp_ = std::make_unique<testing::TempDir>("textile_store_tool");
    catalogue_ = testing::WriteCatalogue(*tmp_ / "cat", 3, 32, 40);
    cv::Mat photo(24, 20, CV_8UC3);
    cv::randu(photo, 0, 255);
    cv::imwrite((catalogue_.root / "samples" / "photo.png").string(), photo);
    std::ofstream(catalogue_.manifest, std::ios::app)
        << R"({"id": "photo", "path": "samples/photo.png", "class": "c9"})" << "\n";
    ids_ = catalogue_.ids;
    ids_.push_back("photo");
    index_ = Index(*tmp_ / "db", {});
  }
  static void TearDownTestSuite() { tmp_.reset(); }

  static testing::CommandResult Index(const fs::path& db, const Args& flags) {
    Args program = {Bin("textile-index"), "--catalogue", catalogue_.manifest.string(), "--db",
                    db.string(), "--ps-method", "robust"};
    program.insert(program.end(), flags.begin(), flags.end());
    return testing::RunCommand(testing::MpiRun(2, program));
  }
  static fs::path SamplePath(const std::string& id) {
    return id == "photo" ? catalogue_.root / "samples" / "photo.png" : catalogue_.root / "samples" / id;
  }
  void SetUp() override { ASSERT_TRUE(testing::ExitedWith(index_, 0)) << "textile-index"; }

  // Runs build/bin/TOOL with the arguments.
  static testing::CommandResult Tool(const std::string& tool, const Args& args) {
    Args argv = {Bin(tool)};
    argv.insert(argv.end(), args.begin(), args.end());
    return testing::RunCommand(argv);
  }

  static std::unique_ptr<testing::TempDir> tmp_;
  static testing::TestCatalogue catalogue_;
  static std::vector<std::string> ids_;
  static testing::CommandResult index_;
};
std::unique_ptr<testing::TempDir> TextileStore::tmp_;
testing::TestCatalogue TextileStore::catalogue_;
std::vector<std::string> TextileStore::ids_;
testing::CommandResult TextileStore::index_;

// One test per ctest process costs one textile-index run each, so the checks of the one good
// store share a test.
TEST_F(TextileStore, ExportEqualsTextileReconstructFileForFileAndStatsCountIt) {
  const std::string db = (*tmp_ / "db").string();
  // One sample with --id: OUT/<id>/ and nothing else.
  for (const std::string id : {"s001", "photo"}) {
    const fs::path reconstructed = *tmp_ / "reconstruct" / id, exported = *tmp_ / ("export_" + id);
    ASSERT_TRUE(testing::ExitedWith(
        Tool("textile-reconstruct", {SamplePath(id).string(), "--out", reconstructed.string(),
                                     "--id", id, "--ps-method", "robust"}),
        0));
    ASSERT_TRUE(testing::ExitedWith(
        Tool("textile-store", {"export", "--db", db, "--out", exported.string(), "--id", id}), 0));
    EXPECT_EQ(Files(exported), 1u);
    EXPECT_EQ(Differences(reconstructed, exported / id), "") << id;
    EXPECT_EQ(Files(exported / id), id == "photo" ? 5u : 10u);  // albedo-only: no geometry files
  }

  // Every sample: the same directories as textile-reconstruct --list.
  const fs::path listed = *tmp_ / "reconstruct_list", exported = *tmp_ / "export_all";
  ASSERT_TRUE(testing::ExitedWith(
      Tool("textile-reconstruct", {"--list", catalogue_.manifest.string(), "--out", listed.string(),
                                   "--ps-method", "robust"}),
      0));
  const auto all = Tool("textile-store", {"export", "--db", db, "--out", exported.string()});
  ASSERT_TRUE(testing::ExitedWith(all, 0));
  EXPECT_NE(all.out.find("exported 4 of 4 samples"), std::string::npos) << all.out;
  EXPECT_EQ(Differences(listed, exported, {"summary.json"}), "");
  for (const auto& id : ids_) EXPECT_EQ(Differences(listed / id, exported / id), "") << id;

  // The GPU maps as stored (what a renderer reads) are the PNGs' pixels.
  store::StoreOptions read_only;
  read_only.read_only = true;
  const auto store = store::FeatureStore::Open(db, read_only);
  for (const char* kind : {"albedo", "normalmap"}) {
    const auto map = store->GetMap("s002", kind);
    ASSERT_TRUE(map) << kind;
    cv::Mat png = cv::imread((listed / "s002" / (std::string(kind) + ".png")).string(),
                             cv::IMREAD_UNCHANGED);
    cv::cvtColor(png, png, cv::COLOR_BGRA2RGBA);
    EXPECT_EQ(cv::norm(store::DecodeMap(*map), png, cv::NORM_INF), 0) << kind;
  }

  const auto stats = Tool("textile-store", {"stats", "--db", db});
  ASSERT_TRUE(testing::ExitedWith(stats, 0));
  EXPECT_NE(stats.out.find("samples 4 (3 with geometry), errors 0"), std::string::npos) << stats.out;
  // 36 vectors per photometric sample (12 methods x 3 data types), 12 for the plain image.
  EXPECT_NE(stats.out.find("features              120"), std::string::npos) << stats.out;
  EXPECT_NE(stats.out.find("gabor/albedo                    4"), std::string::npos) << stats.out;
  EXPECT_NE(stats.out.find("normal                          3"), std::string::npos) << stats.out;
  EXPECT_NE(stats.out.find("albedo_linear                   4"), std::string::npos) << stats.out;
  EXPECT_TRUE(testing::ExitedWith(Tool("textile-store", {"stats", "--db", (*tmp_ / "absent").string()}), 2));
}

TEST_F(TextileStore, VerifyPassesThenNamesTheSamplesOfCorruptedRecords) {
  const auto ok = Tool("textile-store", {"verify", "--db", (*tmp_ / "db").string()});
  EXPECT_TRUE(testing::ExitedWith(ok, 0)) << ok.out;
  EXPECT_NE(ok.out.find("verify: OK"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("4 samples"), std::string::npos) << ok.out;

  // A copy of the (closed) store with one map record overwritten by bytes that are no Map and one
  // feature record deleted, written through RocksDB itself.
  const fs::path bad = *tmp_ / "db_corrupt";
  fs::copy(*tmp_ / "db", bad, fs::copy_options::recursive);
  {
    const testing::RawRocksDb db(bad);
    ASSERT_TRUE(db->Put({}, db.cf("maps"), "s001/normal", "\xff\xff\xff\xff not a Map").ok());
    ASSERT_TRUE(db->Delete({}, db.cf("features"), "gabor/albedo/s002").ok());
  }
  const auto failed = Tool("textile-store", {"verify", "--db", bad.string()});
  EXPECT_TRUE(testing::ExitedWith(failed, 1)) << failed.out;
  EXPECT_NE(failed.out.find("sample 's001': map record 's001/normal' does not parse"),
            std::string::npos)
      << failed.out;
  EXPECT_NE(failed.out.find("sample 's002': record 'gabor/albedo/s002' is missing"),
            std::string::npos)
      << failed.out;
  EXPECT_NE(failed.out.find("FAILED: 2 problems in 2 samples"), std::string::npos) << failed.out;
  EXPECT_EQ(failed.out.find("'s000'"), std::string::npos) << failed.out;
  // The export of the broken sample fails naming it; the others still export.
  const auto exported =
      Tool("textile-store", {"export", "--db", bad.string(), "--out", (*tmp_ / "export_corrupt").string()});
  EXPECT_TRUE(testing::ExitedWith(exported, 1)) << exported.out;
  EXPECT_NE(exported.err.find("s001/normal"), std::string::npos) << exported.err;
  EXPECT_TRUE(fs::exists(*tmp_ / "export_corrupt" / "s000" / "normal.npy"));
  EXPECT_FALSE(fs::exists(*tmp_ / "export_corrupt" / "s001"));
}

TEST_F(TextileStore, AStoreWithoutFloatMapsIsRefusedNamingWhatIsMissing) {
  const std::string db = (*tmp_ / "db_gpu_only").string(), out = (*tmp_ / "export_gpu_only").string();
  ASSERT_TRUE(testing::ExitedWith(Index(db, {"--no-float-maps"}), 0));
  const auto exported = Tool("textile-store", {"export", "--db", db, "--out", out, "--id", "s000"});
  EXPECT_TRUE(testing::ExitedWith(exported, 1));
  EXPECT_NE(exported.err.find("sample 's000': the store holds no 'mask', 'albedo_linear', 'normal', "
                              "'height' map records"),
            std::string::npos)
      << exported.err;
  EXPECT_FALSE(fs::exists(fs::path(out) / "s000"));
  const auto verified = Tool("textile-store", {"verify", "--db", db});
  EXPECT_TRUE(testing::ExitedWith(verified, 0)) << verified.out;  // complete, just not exportable
  EXPECT_NE(verified.out.find("4 samples have no float maps"), std::string::npos) << verified.out;
  const auto absent = Tool("textile-store", {"export", "--db", db, "--out", out, "--id", "nope"});
  EXPECT_TRUE(testing::ExitedWith(absent, 1));
  EXPECT_NE(absent.err.find("no sample 'nope'"), std::string::npos) << absent.err;
}

}  // namespace
}  // namespace textile
