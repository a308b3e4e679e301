// End to end with the real indexer: textile-index writes the store, the server serves it, and
// the client (textile-query, the Python example) asks by id, by upload, by manifest; a server
// following a running textile-index sees its new samples.
#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/testing/query_test_util.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/server_process.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_catalogue.h"

namespace textile::query {
namespace {

using textile::testing::ExitedWith;
using textile::testing::RunCommand;
using textile::testing::ServerProcess;
using textile::testing::TempDir;

std::vector<nlohmann::json> JsonLines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  return out;
}

// A catalogue of photometric samples plus one plain image, indexed by textile-index.
class Client : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("query_client");
    const auto cat = textile::testing::WriteCatalogue(dir_->path() / "cat", 6, 32, 48);
    cv::Mat image(40, 40, CV_8UC3);
    cv::randu(image, 0, 255);
    cv::imwrite((dir_->path() / "cat" / "plain.png").string(), image);
    std::ofstream(cat.manifest, std::ios::app)
        << R"({"id": "plain", "path": "plain.png", "class": "photo"})" << "\n";
    const auto index = RunCommand({testing::Bin("textile-index"), "--catalogue", cat.manifest.string(),
                                   "--db", (dir_->path() / "store").string()});
    ASSERT_TRUE(ExitedWith(index, 0));
    server_ = new ServerProcess({testing::Bin("textile-query-server"), "--db",
                                 (dir_->path() / "store").string(), "--listen", "127.0.0.1:0",
                                 "--tables",
                                 "gabor/albedo,ring/albedo,histogram/albedo,gabor/normal,"
                                 // the plain-image default's transformed tables
                                 "histogram/albedo~sqrt,leung_malik/albedo~centred,ring/albedo~centred,clbp/albedo"});
  }
  static void TearDownTestSuite() {
    delete server_;
    delete dir_;
  }
  static std::vector<std::string> Query(std::vector<std::string> args) {
    args.insert(args.begin(), {testing::Bin("textile-query"), "--server", server_->address()});
    return args;
  }
  static TempDir* dir_;
  static ServerProcess* server_;
};
TempDir* Client::dir_ = nullptr;
ServerProcess* Client::server_ = nullptr;

TEST_F(Client, JsonLinesByIdAndByManifest) {
  auto r = RunCommand(Query({"--id", "s002", "--method", "gabor", "--data", "normal", "--json"}));
  ASSERT_TRUE(ExitedWith(r, 0));
  auto lines = JsonLines(r.out);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["query"], "s002");
  ASSERT_EQ(lines[0]["matches"].size(), 6u);  // the plain image has no normal data
  for (const char* key : {"id", "class", "distance", "rotation_deg"})
    EXPECT_TRUE(lines[0]["matches"][0].contains(key)) << key;
  EXPECT_EQ(lines[0]["matches"][0]["id"], "s002");

  r = RunCommand(Query({"--list", (dir_->path() / "cat" / "manifest.jsonl").string(),
                        "--exclude-self", "--k", "3", "--json", "--method", "gabor", "--data",
                        "albedo"}));
  ASSERT_TRUE(ExitedWith(r, 0)) << r.err;
  lines = JsonLines(r.out);
  ASSERT_EQ(lines.size(), 7u);
  for (const auto& line : lines) {
    ASSERT_EQ(line["matches"].size(), 3u);
    for (const auto& m : line["matches"]) EXPECT_NE(m["id"], line["query"]);
  }
}

TEST_F(Client, UploadsGiveTheStoredVectors) {
  // Uploading a sample's files (a capture, a plain image) featurises them with the indexer's
  // code: the stored sample is found at exactly the distance a stored-id query has to itself.
  for (const auto& [id, path] : std::vector<std::pair<std::string, std::string>>{
           {"s004", "cat/samples/s004"}, {"plain", "cat/plain.png"}}) {
    auto stored = RunCommand(Query({"--id", id, "--method", "gabor", "--data", "albedo", "--json", "--k", "1"}));
    ASSERT_TRUE(ExitedWith(stored, 0));
    const bool image = id == "plain";
    auto upload = RunCommand(Query({image ? "--image" : "--sample", (dir_->path() / path).string(),
                                    "--method", "gabor", "--data", "albedo", "--json", "--k", "1"}));
    ASSERT_TRUE(ExitedWith(upload, 0)) << upload.err;
    const auto a = JsonLines(stored.out)[0]["matches"][0], b = JsonLines(upload.out)[0]["matches"][0];
    EXPECT_EQ(b["id"], id);
    EXPECT_EQ(a["distance"].get<double>(), b["distance"].get<double>()) << id;
  }
}

TEST_F(Client, ErrorsAreReportedPerQuery) {
  auto r = RunCommand(Query({"--id", "missing"}));
  EXPECT_TRUE(ExitedWith(r, 1));
  EXPECT_NE(r.err.find("missing"), std::string::npos);
  r = RunCommand(Query({"--id", "s001", "--method", "nope", "--data", "albedo"}));
  EXPECT_TRUE(ExitedWith(r, 1));
  EXPECT_NE(r.err.find("polarogram"), std::string::npos) << r.err;
}

TEST_F(Client, RoundRobinOverSeveralServers) {
  ServerProcess second({testing::Bin("textile-query-server"), "--db",
                        (dir_->path() / "store").string(), "--listen", "127.0.0.1:0"});
  const std::string both = server_->address() + "," + second.address();
  auto stats = [](const std::string& address) {
    auto stub = testing::Stub(address);
    grpc::ClientContext context;
    v1::StatsResponse s;
    EXPECT_TRUE(stub->Stats(&context, v1::StatsRequest(), &s).ok());
    return s.searches();
  };
  const int64_t before = stats(second.address());
  auto r = RunCommand({testing::Bin("textile-query"), "--server", both, "--list",
                       (dir_->path() / "cat" / "manifest.jsonl").string(), "--json"});
  ASSERT_TRUE(ExitedWith(r, 0)) << r.err;
  EXPECT_EQ(JsonLines(r.out).size(), 7u);
  EXPECT_GT(stats(second.address()), before);  // calls went to both
}

TEST_F(Client, PythonExampleClient) {
  // Debian's interpreter (another python3 may come first in PATH without Debian's packages).
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  if (RunCommand({python, "-c", "import grpc, google.protobuf"}).exit_code != 0)
    GTEST_SKIP() << "python3-grpcio / python3-protobuf not installed (deploy/install_deps.sh)";
  setenv("PYTHONPATH", (std::string(TEXTILE_BINARY_DIR) + "/python").c_str(), 1);
  auto r = RunCommand({python, std::string(TEXTILE_SOURCE_DIR) + "/query/tools/search_example.py",
                       "--server", server_->address(), "--id", "s003", "--k", "4"});
  ASSERT_TRUE(ExitedWith(r, 0)) << r.err;
  EXPECT_NE(r.out.find("s003"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rotation"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("leung_malik/albedo~centred"), std::string::npos) << r.out;  // the default
  r = RunCommand({python, std::string(TEXTILE_SOURCE_DIR) + "/query/tools/search_example.py",
                  "--server", server_->address(), "--id", "s003", "--k", "4", "--fusion",
                  "gabor/albedo,ring/albedo~centred:2"});
  ASSERT_TRUE(ExitedWith(r, 0)) << r.err;
  EXPECT_NE(r.out.find("ring/albedo~centred"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("leung_malik"), std::string::npos) << r.out;
}

TEST_F(Client, FuseFlagTakesTheFusionStudysSyntax) {
  auto r = RunCommand(Query({"--id", "s002", "--fuse", "gabor/albedo:2,ring/albedo~centred",
                             "--per-method", "--k", "3"}));
  ASSERT_TRUE(ExitedWith(r, 0)) << r.err;
  EXPECT_NE(r.out.find("ring/albedo~centred"), std::string::npos) << r.out;
  r = RunCommand(Query({"--id", "s002", "--fuse", "ring/albedo~sqrt"}));
  EXPECT_TRUE(ExitedWith(r, 2)) << r.out << r.err;
  EXPECT_NE(r.err.find("sqrt does not apply to ring"), std::string::npos) << r.err;
}

TEST(Follow, SamplesARunningIndexerAddsBecomeSearchable) {
  TempDir dir("query_follow");
  const auto cat = textile::testing::WriteCatalogue(dir.path() / "cat", 10, 32, 40);
  // The first 3 samples indexed before the server starts.
  const auto first = dir.path() / "first.jsonl";
  {
    std::ifstream in(cat.manifest);
    std::ofstream out(first);
    std::string line;
    for (int i = 0; i < 3 && std::getline(in, line); ++i) out << line << "\n";
  }
  std::filesystem::copy(cat.root / "samples", dir.path() / "samples",
                        std::filesystem::copy_options::recursive);
  ASSERT_TRUE(ExitedWith(RunCommand({testing::Bin("textile-index"), "--catalogue", first.string(),
                                     "--db", (dir / "store").string()}),
                         0));
  ServerProcess server({testing::Bin("textile-query-server"), "--db", (dir / "store").string(),
                        "--listen", "127.0.0.1:0", "--catch-up-interval", "0.3", "--tables",
                        "gabor/albedo"});
  auto stub = testing::Stub(server.address());
  auto samples = [&] {
    grpc::ClientContext context;
    v1::StatsResponse s;
    EXPECT_TRUE(stub->Stats(&context, v1::StatsRequest(), &s).ok());
    return s.samples();
  };
  EXPECT_EQ(samples(), 3);
  // textile-index adds the other 7 while the server runs (it holds the store's lock meanwhile).
  ASSERT_TRUE(ExitedWith(RunCommand({testing::Bin("textile-index"), "--catalogue",
                                     cat.manifest.string(), "--db", (dir / "store").string()}),
                         0));
  // Caught up within a catch-up or two on an idle machine; up to 60 s for a loaded one (a
  // run at load ~10 once waited past the 10 s this allowed before).
  for (int i = 0; i < 600 && samples() < 10; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(samples(), 10);
  v1::SearchRequest request;
  request.set_sample_id("s008");
  request.set_method("gabor");  // the one table served
  request.set_data("albedo");
  v1::SearchResponse response;
  ASSERT_TRUE(testing::Call(*stub, request, &response).ok());
  EXPECT_EQ(response.matches(0).id(), "s008");
  EXPECT_EQ(server.Terminate(), 0);
}

TEST(Load, ConcurrentSearchesWithoutErrorsOrGrowth) {
  TempDir dir("query_load");
#ifdef __SANITIZE_ADDRESS__
  // ASan holds freed memory in its quarantine (256 MB by default) before reuse, so resident
  // memory grows with every allocation the searches free until the quarantine is full: the
  // growth would measure the quarantine, not the server. The server and the load tool (children,
  // which read ASAN_OPTIONS at start) run this test without one; use after free is checked with
  // the quarantine by every other test.
  ASSERT_EQ(setenv("ASAN_OPTIONS", "quarantine_size_mb=0", 1), 0);
#endif
  testing::WriteStore(dir / "store", textile::testing::ProceduralFeatureCatalogue(8, {0, 70}));
  ServerProcess server({testing::Bin("textile-query-server"), "--db", (dir / "store").string(),
                        "--listen", "127.0.0.1:0", "--tables",
                        // an albedo-only catalogue: the plain-image default, and ring/albedo
                        "gabor/albedo,histogram/albedo~sqrt,leung_malik/albedo~centred,"
                        "clbp/albedo,ring/albedo~centred,ring/albedo"});
  const auto r = RunCommand({testing::Bin("textile-query-load"), "--server", server.address(),
                             "--ids", "t000_r0,t003_r1,t007_r0", "--searches", "3000",
                             "--concurrency", "64", "--method", "ring", "--data", "albedo",
                             "--json"});
  ASSERT_TRUE(ExitedWith(r, 0)) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["errors"], 0);
  EXPECT_LE(j["growth"].get<double>(), 0.10);
  EXPECT_EQ(server.Terminate(), 0);
}

}  // namespace
}  // namespace textile::query
