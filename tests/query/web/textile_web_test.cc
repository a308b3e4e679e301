// textile-web as an operator runs it: the query, render and web servers started for real on
// loopback port 0 over a store textile-index wrote from the default catalogue (the one
// deploy/quickstart.sh indexes); every endpoint over HTTP, the page in headless Chromium, each
// server's /metrics through promtool, the access logs.
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/testing/command_runner.h"
#include "tests/testing/read_file.h"
#include "tests/testing/server_process.h"
#include "tests/testing/temp_dir.h"

namespace textile::web {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using textile::testing::ExitedWith;
using textile::testing::RunCommand;
using textile::testing::RunShellCommand;
using textile::testing::ServerProcess;
using textile::testing::TempDir;

std::string Bin(const std::string& name) { return std::string(TEXTILE_BINARY_DIR) + "/bin/" + name; }

// "metrics on HOST:PORT", printed right after the listening line.
std::string MetricsAddress(ServerProcess& server) {
  const std::regex line("metrics on (\\S+)");
  for (int i = 0; i < 100; ++i) {
    std::smatch match;
    const std::string out = server.Stdout();
    if (std::regex_search(out, match, line)) return match[1];
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return "";
}

httplib::Client Client(const std::string& address) {
  httplib::Client client("http://" + address);
  client.set_read_timeout(120, 0);
  return client;
}

bool Installed(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
  return false;
}

const char kSample[] = "c01_twill_2_2_r00";

class TextileWeb : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("textile_web");
    const fs::path catalogue = dir_->path() / "catalogue", store = dir_->path() / "store";
    ASSERT_TRUE(ExitedWith(RunCommand({Bin("textile-synth"), "--default-catalogue", "--out", catalogue.string(),
                                       "--quiet"}), 0));
    ASSERT_TRUE(ExitedWith(RunCommand({Bin("textile-index"), "--catalogue", (catalogue / "manifest.jsonl").string(),
                                       "--db", store.string()}), 0));
    const std::vector<std::string> watched = {"--listen", "127.0.0.1:0", "--metrics-listen", "127.0.0.1:0"};
    auto with = [&](std::vector<std::string> argv, const std::string& log) {
      argv.insert(argv.end(), watched.begin(), watched.end());
      argv.insert(argv.end(), {"--access-log", (dir_->path() / log).string()});
      return argv;
    };
    query_ = new ServerProcess(with({Bin("textile-query-server"), "--db", store.string()}, "query.log"));
    render_ = new ServerProcess(with({Bin("textile-render-server"), "--db", store.string()}, "render.log"));
    web_ = new ServerProcess(with({Bin("textile-web"), "--query", query_->address(), "--render",
                                   render_->address()}, "web.log"));
  }
  static void TearDownTestSuite() {
    for (ServerProcess* server : {web_, render_, query_}) delete server;
    delete dir_;
  }
  static json Json(const httplib::Result& result) { return json::parse(result->body, nullptr, false); }
  static httplib::Result PostJson(const std::string& path, const json& body) {
    return Client(web_->address()).Post(path.c_str(), body.dump(), "application/json");
  }
  static std::string Photo() {  // a capture's first image, a plain photo as a user uploads it
    return testing::ReadFile(dir_->path() / "catalogue" / "c03_basket" / "r00" / "001.png");
  }

  static TempDir* dir_;
  static ServerProcess *query_, *render_, *web_;
};
TempDir* TextileWeb::dir_ = nullptr;
ServerProcess* TextileWeb::query_ = nullptr;
ServerProcess* TextileWeb::render_ = nullptr;
ServerProcess* TextileWeb::web_ = nullptr;

TEST_F(TextileWeb, HealthzReportsBothBackends) {
  auto result = Client(web_->address()).Get("/healthz");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 200);
  EXPECT_EQ(Json(result), json({{"status", "SERVING"}, {"query", "SERVING"}, {"render", "SERVING"}}));
  EXPECT_EQ(result->get_header_value("X-Request-Id").size(), 16u);
}

TEST_F(TextileWeb, ListsTheWholeCatalogueAndPages) {
  auto all = Json(Client(web_->address()).Get("/api/samples?limit=100"));
  ASSERT_EQ(all["samples"].size(), 18u) << all;
  EXPECT_EQ(all["total"], "18");  // int64 in protobuf's JSON mapping: a string
  std::vector<std::string> ids;
  for (const auto& s : all["samples"]) ids.push_back(s["id"]);
  EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
  EXPECT_EQ(all["samples"][0]["class_name"], "c00_plain");
  auto page = Json(Client(web_->address()).Get("/api/samples?offset=15&limit=10"));
  ASSERT_EQ(page["samples"].size(), 3u);
  EXPECT_EQ(page["samples"][0]["id"], ids[15]);

  auto bad = Client(web_->address()).Get("/api/samples?limit=5000");
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(Json(bad)["error"].get<std::string>().find("limit 5000"), std::string::npos) << bad->body;
  bad = Client(web_->address()).Get("/api/samples?offset=ten");
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(bad->body.find("offset"), std::string::npos) << bad->body;
}

TEST_F(TextileWeb, OneSampleAndAnUnknownOne) {
  auto sample = Json(Client(web_->address()).Get((std::string("/api/samples/") + kSample).c_str()));
  EXPECT_EQ(sample["id"], kSample);
  EXPECT_EQ(sample["class_name"], "c01_twill_2_2");
  EXPECT_EQ(sample["lights"], 4);
  EXPECT_FALSE(sample["tables"].empty());
  auto missing = Client(web_->address()).Get("/api/samples/no_such_cloth");
  EXPECT_EQ(missing->status, 404);
  EXPECT_EQ(Json(missing)["code"], "NOT_FOUND");
  EXPECT_EQ(Json(missing)["backend"], "query");
  EXPECT_NE(missing->body.find("no_such_cloth"), std::string::npos);
}

TEST_F(TextileWeb, SearchById) {
  auto result = PostJson("/api/search", {{"sample_id", kSample}, {"k", 5}});
  ASSERT_EQ(result->status, 200) << result->body;
  const json matches = Json(result)["matches"];
  ASSERT_EQ(matches.size(), 5u);
  for (const auto& m : matches)
    for (const char* key : {"id", "class_name", "distance", "rotation_deg"}) EXPECT_TRUE(m.contains(key)) << m;
  EXPECT_EQ(matches[0]["id"], kSample);
  EXPECT_EQ(matches[0]["distance"], 0.0);
  EXPECT_EQ(matches[1]["class_name"], "c01_twill_2_2");  // its own class's other rotations next

  EXPECT_EQ(PostJson("/api/search", {{"sample_id", "no_such_cloth"}, {"k", 5}})->status, 404);
  auto bad = PostJson("/api/search", {{"sample_id", kSample}, {"kay", 5}});
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(bad->body.find("kay"), std::string::npos) << bad->body;
  bad = PostJson("/api/search", {{"sample_id", kSample}, {"method", "no_method"}});
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(Client(web_->address()).Post("/api/search", "{not json", "application/json")->status, 400);
}

TEST_F(TextileWeb, SearchByUploadedPhoto) {
  const httplib::MultipartFormDataItems form = {{"image", Photo(), "basket.png", "image/png"}, {"k", "5", "", ""}};
  auto result = Client(web_->address()).Post("/api/search", form);
  ASSERT_EQ(result->status, 200) << result->body;
  const json matches = Json(result)["matches"];
  ASSERT_EQ(matches.size(), 5u);
  EXPECT_EQ(matches[0]["class_name"], "c03_basket");  // a photo of basket weave finds basket weave

  const httplib::MultipartFormDataItems no_image = {{"k", "5", "", ""}};
  result = Client(web_->address()).Post("/api/search", no_image);
  EXPECT_EQ(result->status, 400);
  EXPECT_NE(result->body.find("'image'"), std::string::npos) << result->body;
  const httplib::MultipartFormDataItems not_an_image = {{"image", "not a png", "x.png", "image/png"}};
  EXPECT_EQ(Client(web_->address()).Post("/api/search", not_an_image)->status, 400);
}

TEST_F(TextileWeb, RendersPngs) {
  auto result = PostJson("/api/render", {{"sample_id", kSample}, {"width", 256}, {"height", 256}});
  ASSERT_EQ(result->status, 200) << result->body;
  EXPECT_EQ(result->get_header_value("Content-Type"), "image/png");
  cv::Mat image = cv::imdecode(std::vector<uchar>(result->body.begin(), result->body.end()), cv::IMREAD_COLOR);
  EXPECT_EQ(image.cols, 256);
  EXPECT_EQ(image.rows, 256);

  result = PostJson("/api/render", {{"sample_id", kSample}, {"match_id", "c01_twill_2_2_r01"}, {"rotation_deg", -30},
                                    {"geometry", "sphere"}, {"width", 96}, {"height", 96},
                                    {"lights", {{{"x", 1}, {"y", 0.5}, {"z", 1}}}}});
  ASSERT_EQ(result->status, 200) << result->body;
  image = cv::imdecode(std::vector<uchar>(result->body.begin(), result->body.end()), cv::IMREAD_COLOR);
  EXPECT_EQ(image.cols, 192);  // two panels
  EXPECT_EQ(image.rows, 96);

  auto thumbnail = Client(web_->address()).Get((std::string("/api/samples/") + kSample + "/thumbnail?size=64").c_str());
  ASSERT_EQ(thumbnail->status, 200);
  image = cv::imdecode(std::vector<uchar>(thumbnail->body.begin(), thumbnail->body.end()), cv::IMREAD_COLOR);
  EXPECT_EQ(image.cols, 64);

  EXPECT_EQ(PostJson("/api/render", {{"sample_id", "no_such_cloth"}})->status, 404);
  auto bad = PostJson("/api/render", {{"sample_id", kSample}, {"geometry", "cube"}});
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(Json(bad)["backend"], "render");
  EXPECT_NE(bad->body.find("cube"), std::string::npos) << bad->body;
  EXPECT_EQ(Client(web_->address()).Get("/api/samples/x/thumbnail?size=4")->status, 400);
}

TEST_F(TextileWeb, ServesThePageFromTheBinary) {
  auto page = Client(web_->address()).Get("/");
  ASSERT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_EQ(page->body, testing::ReadFile(fs::path(TEXTILE_SOURCE_DIR) / "query/web/static/index.html"));
  EXPECT_EQ(Client(web_->address()).Get("/app.js")->body,
            testing::ReadFile(fs::path(TEXTILE_SOURCE_DIR) / "query/web/static/app.js"));
  EXPECT_EQ(Client(web_->address()).Get("/nothing.here")->status, 404);
  EXPECT_EQ(Client(web_->address()).Get("/api/unknown/route")->status, 404);
}

TEST_F(TextileWeb, ABackendDownIs503) {
  // Nothing listens on port 1 of loopback.
  ServerProcess web({Bin("textile-web"), "--query", "127.0.0.1:1", "--render", render_->address(), "--listen",
                     "127.0.0.1:0", "--backend-timeout-seconds", "5"});
  auto samples = Client(web.address()).Get("/api/samples");
  EXPECT_EQ(samples->status, 503);
  EXPECT_EQ(Json(samples)["code"], "UNAVAILABLE");
  EXPECT_EQ(Json(samples)["backend"], "query");
  auto health = Client(web.address()).Get("/healthz");
  EXPECT_EQ(health->status, 503);
  EXPECT_EQ(Json(health)["render"], "SERVING");
  EXPECT_EQ(Json(health)["status"], "NOT_SERVING");
  EXPECT_EQ(web.Terminate(), 0);  // SIGTERM: drains and exits 0
  EXPECT_NE(web.Stderr().find("SIGTERM"), std::string::npos);
}

TEST_F(TextileWeb, AccessLogsCarryTheRequestIdIntoTheBackends) {
  httplib::Headers headers = {{"X-Request-Id", "trace-1234"}};
  auto result = Client(web_->address()).Get("/api/samples/c00_plain_r00", headers);
  ASSERT_EQ(result->status, 200);
  EXPECT_EQ(result->get_header_value("X-Request-Id"), "trace-1234");
  const auto find = [&](const std::string& log) {
    std::ifstream in(dir_->path() / log);
    for (std::string line; std::getline(in, line);) {
      const json entry = json::parse(line);
      if (entry["request_id"] == "trace-1234") return entry;
    }
    return json();
  };
  const json web = find("web.log"), query = find("query.log");
  ASSERT_FALSE(web.is_null());
  ASSERT_FALSE(query.is_null());
  for (const char* key : {"time", "service", "method", "peer", "code", "ms", "bytes", "request_id"})
    EXPECT_TRUE(web.contains(key) && query.contains(key)) << key;
  EXPECT_EQ(web["method"], "GET /api/samples/{id}");
  EXPECT_EQ(web["code"], "200");
  EXPECT_EQ(web["bytes"], int64_t(result->body.size()));
  EXPECT_EQ(query["service"], "textile.v1.QueryService");
  EXPECT_EQ(query["method"], "GetSample");
  EXPECT_EQ(query["code"], "OK");
  EXPECT_TRUE(std::regex_match(web["time"].get<std::string>(),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)")));
}

TEST_F(TextileWeb, MetricsPassPromtool) {
  if (!Installed("promtool")) GTEST_SKIP() << "promtool (Debian prometheus) is not installed";
  // A search, and a render asked twice: the second is a cache hit.
  ASSERT_EQ(PostJson("/api/search", {{"sample_id", kSample}, {"k", 5}})->status, 200);
  for (int i = 0; i < 2; ++i) PostJson("/api/render", {{"sample_id", kSample}, {"width", 64}, {"height", 64}});
  const std::map<std::string, std::vector<std::string>> expected = {
      {"query", {"textile_requests_total{code=\"OK\",method=\"Search\",service=\"textile.v1.QueryService\"}",
                 "textile_catalogue_samples 18", "textile_snapshot_version ", "textile_catch_up_lag_seconds ",
                 "textile_resident_bytes "}},
      {"render", {"textile_requests_total{code=\"OK\",method=\"Render\",service=\"textile.v1.RenderService\"}",
                  "textile_render_cache_hits_total ", "textile_resident_bytes "}},
      {"web", {"textile_requests_total{code=\"200\",method=\"POST /api/render\",service=\"http\"}"}}};
  const std::map<std::string, ServerProcess*> servers = {{"query", query_}, {"render", render_}, {"web", web_}};
  for (const auto& [name, server] : servers) {
    const std::string address = MetricsAddress(*server);
    ASSERT_FALSE(address.empty()) << name << " printed no 'metrics on' line";
    auto result = Client(address).Get("/metrics");
    ASSERT_EQ(result->status, 200);
    const fs::path file = dir_->path() / (name + ".metrics");
    std::ofstream(file) << result->body;
    const auto check = RunShellCommand("promtool check metrics < " + file.string());
    EXPECT_TRUE(ExitedWith(check, 0)) << name << ": " << check.out << check.err;
    for (const std::string& needle : expected.at(name))
      EXPECT_NE(result->body.find(needle), std::string::npos) << name << " lacks " << needle;
    for (const char* family : {"textile_request_duration_seconds_bucket{", "textile_requests_in_flight "})
      EXPECT_NE(result->body.find(family), std::string::npos) << name << " lacks " << family;
  }
  const std::string render = Client(MetricsAddress(*render_)).Get("/metrics")->body;
  std::smatch hits;
  ASSERT_TRUE(std::regex_search(render, hits, std::regex("textile_render_cache_hits_total (\\d+)")));
  EXPECT_GE(std::stoi(hits[1]), 1);
}

// Where the browser test leaves its screenshots (kept after the run, to look at).
fs::path ScreenshotDir() { return fs::path(TEXTILE_BINARY_DIR) / "tests" / "textile_web_screenshots"; }

TEST_F(TextileWeb, SamplePageDomAfterItsJavaScript) {
  if (!Installed("chromium")) GTEST_SKIP() << "chromium is not installed";
  testing::CommandOptions options;
  options.timeout_s = 180;
  const auto dump = RunCommand({"chromium", "--headless", "--no-sandbox", "--disable-gpu", "--dump-dom",
                                "--virtual-time-budget=30000", "--user-data-dir=" + (dir_->path() / "dump").string(),
                                "http://" + web_->address() + "/?sample=" + kSample}, options);
  ASSERT_TRUE(ExitedWith(dump, 0)) << dump.err;
  const std::regex match("data-match-id=\"([^\"]+)\"");
  std::set<std::string> ids;
  for (auto it = std::sregex_iterator(dump.out.begin(), dump.out.end(), match); it != std::sregex_iterator(); ++it)
    ids.insert((*it)[1]);
  EXPECT_GE(ids.size(), 5u) << dump.out;
  EXPECT_FALSE(ids.count(kSample));  // the page leaves the sample itself out
}

TEST_F(TextileWeb, BrowsesSearchesAndRelightsInChromium) {
  if (!Installed("chromium")) GTEST_SKIP() << "chromium is not installed";
  const fs::path photo = dir_->path() / "catalogue" / "c03_basket" / "r00" / "001.png";
  fs::remove_all(ScreenshotDir());
  testing::CommandOptions options;
  options.timeout_s = 540;
  const auto run = RunCommand({"/usr/bin/python3", std::string(TEXTILE_SOURCE_DIR) + "/tests/query/web/browser_check.py",
                               "--url", "http://" + web_->address(), "--sample", kSample, "--photo", photo.string(),
                               "--out", ScreenshotDir().string()}, options);
  const json report = json::parse(run.out, nullptr, false);
  ASSERT_TRUE(report.is_object()) << run.out << run.err;
  ASSERT_FALSE(report.contains("error")) << report.dump(2);
  EXPECT_EQ(report["grid_cards"], 18);
  EXPECT_EQ(report["sample_title"], kSample);
  EXPECT_GE(report["match_ids"].size(), 5u);
  // The first match is chosen for the side-by-side view, turned by its rotation.
  EXPECT_EQ(report["pair_title"].get<std::string>().rfind("Side by side with " +
                                                          report["match_ids"][0].get<std::string>() + ", turned ", 0),
            0u) << report["pair_title"];
  EXPECT_NE(report["light_before"], report["light_after"]);
  EXPECT_NE(report["preview_before"], report["preview_after"]);  // the dragged light changed the render
  ASSERT_GE(report["upload_match_ids"].size(), 5u);
  EXPECT_EQ(report["upload_match_ids"][0].get<std::string>().rfind("c03_basket", 0), 0u) << report;
  EXPECT_TRUE(report["console_errors"].empty()) << report["console_errors"];
  for (const char* shot : {"grid.png", "sample.png", "after_drag.png", "upload.png"}) {
    const cv::Mat image = cv::imread((ScreenshotDir() / shot).string());
    EXPECT_GE(image.cols, 1000) << shot;
  }
}

}  // namespace
}  // namespace textile::web
