// textile-render-server started for real (its binary, a RocksDB store in a temp dir, loopback
// port 0, Mesa EGL), called over gRPC: images, the cache, every refused request, deadlines,
// bounded concurrency, side by side, health and reflection, SIGTERM drain, no EGL.
#include <csignal>
#include <filesystem>
#include <fstream>
#include <future>
#include <thread>

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "proto/grpc_health.grpc.pb.h"
#include "grpc_reflection_client.grpc.pb.h"
#include "indexer/store/feature_store.h"
#include "proto/textile/v1/render.grpc.pb.h"
#include "tests/testing/child_process.h"
#include "tests/testing/render_maps.h"
#include "tests/testing/temp_dir.h"

namespace textile::render {
namespace {

namespace fs = std::filesystem;
using std::chrono_literals::operator""s;
using std::chrono_literals::operator""ms;

// A store with two samples, "a" and "b", in a directory of its own.
std::unique_ptr<testing::TempDir> MakeStore() {
  auto dir = std::make_unique<testing::TempDir>("render_service");
  auto store = store::FeatureStore::Open(*dir / "store");
  testing::CommitSurface(*store, testing::ProceduralSurface(31, 64, 3, "a"));
  testing::CommitSurface(*store, testing::ProceduralSurface(32, 64, 3, "b"), /*raw_maps=*/true);
  return dir;
}

class Server {
 public:
  Server(const fs::path& db, const std::vector<std::string>& flags = {},
         const std::vector<std::string>& environment = {}) {
    std::vector<std::string> argv = {TEXTILE_BINARY_DIR "/bin/textile-render-server", "--db", db.string(),
                                     "--listen", "127.0.0.1:0"};
    argv.insert(argv.end(), flags.begin(), flags.end());
    process_ = std::make_unique<testing::ChildProcess>(argv, environment);
    const std::string line = process_->ReadLine(60000ms);
    const std::string prefix = "listening on 127.0.0.1:";
    EXPECT_EQ(line.rfind(prefix, 0), 0u) << line;
    address_ = line.substr(std::string("listening on ").size());
    EXPECT_GT(std::stoi(line.substr(prefix.size())), 0);
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(64 << 20);
    channel_ = grpc::CreateCustomChannel(address_, grpc::InsecureChannelCredentials(), args);
    EXPECT_TRUE(channel_->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(30)));
    stub_ = v1::RenderService::NewStub(channel_);
  }
  v1::RenderService::Stub& stub() { return *stub_; }
  std::shared_ptr<grpc::Channel> channel() { return channel_; }
  testing::ChildProcess& process() { return *process_; }

 private:
  std::unique_ptr<testing::ChildProcess> process_;
  std::string address_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::RenderService::Stub> stub_;
};

v1::RenderRequest Request(const std::string& id, const std::string& geometry = "teapot", int size = 96) {
  v1::RenderRequest r;
  r.set_sample_id(id);
  r.set_geometry(geometry);
  r.set_width(size);
  r.set_height(size);
  return r;
}

grpc::Status Call(v1::RenderService::Stub& stub, const v1::RenderRequest& request, v1::RenderResponse* response,
                  std::chrono::milliseconds timeout = 120000ms) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + timeout);
  return stub.Render(&context, request, response);
}

cv::Mat Decode(const v1::RenderResponse& response) {
  const std::vector<uchar> bytes(response.png().begin(), response.png().end());
  return cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
}

class RenderService : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = MakeStore().release();
    server_ = new Server(*dir_ / "store");
  }
  static void TearDownTestSuite() {
    delete server_;
    delete dir_;
  }
  static testing::TempDir* dir_;
  static Server* server_;
};
testing::TempDir* RenderService::dir_ = nullptr;
Server* RenderService::server_ = nullptr;

TEST_F(RenderService, RendersAPngWithItsTriangleCount) {
  v1::RenderResponse response;
  const grpc::Status status = Call(server_->stub(), Request("a"), &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  const cv::Mat image = Decode(response);
  ASSERT_EQ(image.cols, 96);
  ASSERT_EQ(image.rows, 96);
  EXPECT_EQ(response.width(), 96);
  EXPECT_GT(response.triangles(), 100);
  EXPECT_FALSE(response.cached());
  EXPECT_NE(response.device().find("EGL"), std::string::npos) << response.device();
  EXPECT_GT(response.timings().draw_ms(), 0);
  // The teapot covers part of the frame: not all background.
  cv::Mat grey;
  cv::absdiff(image, cv::Scalar(128, 128, 128), grey);
  EXPECT_GT(cv::countNonZero(grey.reshape(1) > 20), 96 * 96 / 10);
}

TEST_F(RenderService, RawAndPngMapsBothRender) {
  v1::RenderResponse response;
  EXPECT_TRUE(Call(server_->stub(), Request("b", "plane", 64), &response).ok());  // "b" holds raw maps
  EXPECT_EQ(Decode(response).cols, 64);
}

TEST_F(RenderService, IdenticalRequestsComeFromTheCache) {
  v1::RenderRequest request = Request("a", "torus", 80);
  v1::RenderResponse first, second;
  ASSERT_TRUE(Call(server_->stub(), request, &first).ok());
  ASSERT_TRUE(Call(server_->stub(), request, &second).ok());
  EXPECT_FALSE(first.cached());
  EXPECT_TRUE(second.cached());
  EXPECT_EQ(first.png(), second.png());
  EXPECT_EQ(first.triangles(), second.triangles());
  // A different light is a different image.
  *request.add_lights() = v1::Light();
  request.mutable_lights(0)->set_z(1);
  v1::RenderResponse third;
  ASSERT_TRUE(Call(server_->stub(), request, &third).ok());
  EXPECT_FALSE(third.cached());
  EXPECT_NE(third.png(), first.png());
}

// Every refused request gets its code and a message naming the cause (one server for the table).
TEST_F(RenderService, RefusedRequestsGetACodeAndAClearMessage) {
  struct Case {
    std::function<void(v1::RenderRequest*)> edit;
    grpc::StatusCode code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](auto* r) { r->set_sample_id("nope"); }, grpc::StatusCode::NOT_FOUND, "sample 'nope' is not in the store"},
      {[](auto* r) { r->set_width(5000); }, grpc::StatusCode::INVALID_ARGUMENT, "size 5000x96 over the limit 2048x2048"},
      {[](auto* r) { r->mutable_camera()->set_elevation_deg(std::nan("")); }, grpc::StatusCode::INVALID_ARGUMENT,
       "camera elevation_deg is NaN"},
      {[](auto* r) { r->add_lights(); }, grpc::StatusCode::INVALID_ARGUMENT, "light 0: zero direction"},
      {[](auto* r) { r->set_geometry("cube"); }, grpc::StatusCode::INVALID_ARGUMENT, "unknown geometry 'cube'"},
      {[](auto* r) { r->set_mode("wireframe"); }, grpc::StatusCode::INVALID_ARGUMENT, "unknown mode 'wireframe'"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    v1::RenderRequest request = Request("a");
    c.edit(&request);
    v1::RenderResponse response;
    const grpc::Status status = Call(server_->stub(), request, &response);
    EXPECT_EQ(status.error_code(), c.code) << status.error_message();
    EXPECT_NE(status.error_message().find(c.message), std::string::npos) << status.error_message();
  }
}

TEST_F(RenderService, SideBySideShowsTheMatchTurned) {
  v1::SideBySideRequest pair;
  *pair.mutable_view() = Request("a", "plane", 64);
  pair.mutable_view()->mutable_camera()->set_top(true);
  pair.set_match_id("b");
  pair.set_rotation_deg(90);
  v1::RenderResponse both, query, match;
  grpc::ClientContext context;
  ASSERT_TRUE(server_->stub().RenderSideBySide(&context, pair, &both).ok());
  v1::RenderRequest turned = pair.view();
  turned.set_sample_id("b");
  turned.set_rotation_deg(90);
  ASSERT_TRUE(Call(server_->stub(), pair.view(), &query).ok());
  ASSERT_TRUE(Call(server_->stub(), turned, &match).ok());
  const cv::Mat image = Decode(both);
  ASSERT_EQ(image.cols, 128);
  ASSERT_EQ(image.rows, 64);
  EXPECT_EQ(cv::norm(image(cv::Rect(0, 0, 64, 64)), Decode(query), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(image(cv::Rect(64, 0, 64, 64)), Decode(match), cv::NORM_INF), 0);
  // The match is shown turned: not the unturned one.
  v1::RenderRequest plain = turned;
  plain.set_rotation_deg(0);
  v1::RenderResponse unturned;
  ASSERT_TRUE(Call(server_->stub(), plain, &unturned).ok());
  EXPECT_GT(cv::norm(image(cv::Rect(64, 0, 64, 64)), Decode(unturned), cv::NORM_INF), 50);
}

TEST_F(RenderService, ARenderPastItsDeadlineIsAbandoned) {
  v1::RenderResponse response;
  const grpc::Status status = Call(server_->stub(), Request("a", "teapot", 1024), &response, 30ms);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
  // The server goes on serving.
  EXPECT_TRUE(Call(server_->stub(), Request("a", "sphere", 64), &response).ok());
}

TEST_F(RenderService, HealthAndReflection) {
  auto health = grpc::health::v1::Health::NewStub(server_->channel());
  grpc::health::v1::HealthCheckRequest request;
  request.set_service("textile.v1.RenderService");
  grpc::health::v1::HealthCheckResponse response;
  grpc::ClientContext context;
  ASSERT_TRUE(health->Check(&context, request, &response).ok());
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING);

  auto reflection = grpc::reflection::v1alpha::ServerReflection::NewStub(server_->channel());
  grpc::ClientContext reflection_context;
  auto stream = reflection->ServerReflectionInfo(&reflection_context);
  grpc::reflection::v1alpha::ServerReflectionRequest list;
  list.set_list_services("");
  ASSERT_TRUE(stream->Write(list));
  stream->WritesDone();
  grpc::reflection::v1alpha::ServerReflectionResponse services;
  ASSERT_TRUE(stream->Read(&services));
  std::vector<std::string> names;
  for (const auto& s : services.list_services_response().service()) names.push_back(s.name());
  EXPECT_NE(std::find(names.begin(), names.end(), "textile.v1.RenderService"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "grpc.health.v1.Health"), names.end());
  EXPECT_TRUE(stream->Finish().ok());
}

TEST(RenderServer, BoundedQueueRefusesTheOverflow) {
  const auto dir = MakeStore();
  {
    Server server(*dir / "store", {"--queue", "1"});
    std::vector<std::future<grpc::Status>> calls;
    for (int i = 0; i < 4; ++i) {
      calls.push_back(std::async(std::launch::async, [&, i] {
        v1::RenderRequest r = Request("a", "teapot", 512);
        r.mutable_camera()->set_azimuth_deg(10 * i);
        v1::RenderResponse response;
        return Call(server.stub(), r, &response);
      }));
    }
    int ok = 0, refused = 0;
    for (auto& call : calls) {
      const grpc::Status s = call.get();
      if (s.ok()) ++ok;
      if (s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
        ++refused;
        EXPECT_NE(s.error_message().find("render of sample 'a': render queue full"), std::string::npos)
            << s.error_message();
      }
    }
    EXPECT_GE(ok, 1);
    EXPECT_GE(refused, 1);
    EXPECT_EQ(ok + refused, 4);
  }
}

TEST(RenderServer, SigtermDrainsTheCallInFlightAndExitsZero) {
  const auto dir = MakeStore();
  {
    Server server(*dir / "store");
    auto call = std::async(std::launch::async, [&] {
      v1::RenderResponse response;
      const grpc::Status status = Call(server.stub(), Request("a", "teapot", 768), &response);
      return std::make_pair(status, response.png().size());
    });
    std::this_thread::sleep_for(300ms);  // the call is in flight (a 768 px teapot takes longer)
    server.process().Signal(SIGTERM);
    const auto [status, bytes] = call.get();
    EXPECT_TRUE(status.ok()) << status.error_message();
    EXPECT_GT(bytes, 1000u);
    EXPECT_EQ(server.process().Wait(), 0) << server.process().Stderr();
    EXPECT_NE(server.process().Stderr().find("draining"), std::string::npos);
  }
}

TEST(RenderServer, AbandonedRendersAreCounted) {
  const auto dir = MakeStore();
  {
    Server server(*dir / "store");
    v1::RenderResponse response;
    EXPECT_EQ(Call(server.stub(), Request("a", "teapot", 1024), &response, 50ms).error_code(),
              grpc::StatusCode::DEADLINE_EXCEEDED);
    std::this_thread::sleep_for(500ms);  // the worker reaches its next checkpoint
    server.process().Signal(SIGTERM);
    EXPECT_EQ(server.process().Wait(), 0);
    EXPECT_NE(server.process().Stderr().find("0 renders, 1 abandoned"), std::string::npos) << server.process().Stderr();
  }
}

// A client that sends no deadline cannot hold a render worker longer than --max-call-seconds.
TEST(RenderServer, TheServerCapsACallWithoutADeadline) {
  const auto dir = MakeStore();
  {
    Server server(*dir / "store", {"--max-call-seconds", "0.05"});
    v1::RenderResponse response;
    grpc::ClientContext context;  // no deadline
    const grpc::Status status = server.stub().Render(&context, Request("a", "teapot", 1024), &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
    std::this_thread::sleep_for(500ms);  // the worker reaches its next checkpoint
    server.process().Signal(SIGTERM);
    EXPECT_EQ(server.process().Wait(), 0);
    EXPECT_NE(server.process().Stderr().find("0 renders, 1 abandoned"), std::string::npos) << server.process().Stderr();
  }
}

TEST_F(RenderService, ARequestOverTheSizeLimitIsRefused) {
  v1::RenderRequest request = Request("a");
  request.set_sample_id(std::string(2 << 20, 'x'));  // over the default --max-request-bytes (1 MiB)
  v1::RenderResponse response;
  const grpc::Status status = Call(server_->stub(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  EXPECT_TRUE(Call(server_->stub(), Request("a", "sphere", 48), &response).ok());  // still serving
}

// The serving status of textile.v1.RenderService (grpc.health.v1).
grpc::health::v1::HealthCheckResponse::ServingStatus Health(Server& server) {
  auto health = grpc::health::v1::Health::NewStub(server.channel());
  grpc::health::v1::HealthCheckRequest request;
  request.set_service("textile.v1.RenderService");
  grpc::health::v1::HealthCheckResponse check;
  grpc::ClientContext context;
  EXPECT_TRUE(health->Check(&context, request, &check).ok());
  return check.status();
}

TEST(RenderServer, WithoutEglRendersAreUnavailable) {
  const auto dir = MakeStore();
  {
    // No EGL vendor library: glvnd finds no driver, so no display can be opened.
    Server server(*dir / "store", {}, {"__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/egl_vendor.json"});
    v1::RenderResponse response;
    const grpc::Status status = Call(server.stub(), Request("a"), &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE);
    EXPECT_NE(status.error_message().find("no EGL display"), std::string::npos) << status.error_message();
    EXPECT_EQ(Health(server), grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  }
}

TEST(RenderServer, CorruptStoreIsReportedThroughHealthAndDataLoss) {
  testing::TempDir dir("render_corrupt_store");
  {
    auto store = store::FeatureStore::Open(dir / "store");
    testing::CommitSurface(*store, testing::ProceduralSurface(31, 64, 3, "a"));
    store->Flush();  // into SST files (else the records are in the WAL only)
  }
  // Every SST's first data block damaged (it starts at offset 0; the footer and index are intact).
  for (const auto& entry : fs::directory_iterator(dir / "store")) {
    if (entry.path().extension() != ".sst") continue;
    std::fstream f(entry.path(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(40);
    f.write("\x5a\x5a\x5a\x5a\x5a\x5a\x5a\x5a\x5a\x5a\x5a\x5a\x5a\x5a\x5a\x5a", 16);
  }
  // The damage shows when the server opens the store (its schema key is in a damaged SST) or at
  // the first read: either way the call gets DATA_LOSS with the cause and the health turns.
  Server server(dir / "store");
  v1::RenderResponse response;
  const grpc::Status status = Call(server.stub(), Request("a"), &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DATA_LOSS) << status.error_message();
  EXPECT_NE(status.error_message().find("Corruption"), std::string::npos) << status.error_message();
  EXPECT_EQ(Health(server), grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  server.process().Signal(SIGTERM);
  EXPECT_EQ(server.process().Wait(), 0) << server.process().Stderr();
  EXPECT_NE(server.process().Stderr().find("store unusable, now NOT_SERVING"), std::string::npos)
      << server.process().Stderr();
}

TEST(RenderServer, StoreThatCannotBeOpenedIsNotServingWithTheCause) {
  testing::TempDir dir("render_no_store");
  Server server(dir / "missing");
  EXPECT_EQ(Health(server), grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  v1::RenderResponse response;
  const grpc::Status status = Call(server.stub(), Request("a"), &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DATA_LOSS);
  EXPECT_NE(status.error_message().find("no database here"), std::string::npos) << status.error_message();
  server.process().Signal(SIGTERM);
  EXPECT_EQ(server.process().Wait(), 0) << server.process().Stderr();
}

}  // namespace
}  // namespace textile::render
