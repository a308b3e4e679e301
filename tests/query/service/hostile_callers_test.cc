// Callers that send what no client should, against the real textile-query-server on loopback
// port 0: path-like, NUL-holding and 20,000-character ids and names, k of 0, -1 and 10^9, 10,000
// fusion weights, NaN and infinite vectors, deadlines of 0 and 10^6 s, 500 idle connections.
// Each gets its status, and a normal search still succeeds after (and during) each.
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>

#include "tests/testing/query_test_util.h"
#include "tests/testing/server_process.h"
#include "tests/testing/temp_dir.h"

namespace textile::query {
namespace {

using textile::testing::FeatureSample;
using textile::testing::ServerProcess;
using textile::testing::TempDir;

constexpr int kIdleConnections = 500;
// The longest status message a caller gets back: its bad input is named, not echoed whole.
constexpr size_t kMaxMessage = 2048;

const std::vector<FeatureSample>& Catalogue() {
  static const auto samples = textile::testing::ProceduralFeatureCatalogue(6, {0, 40});
  return samples;
}

// Descriptors for the idle connections and their server-side ends (both processes: the server
// inherits the limit).
void RaiseOpenFileLimit(rlim_t wanted) {
  rlimit limit{};
  ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &limit), 0);
  if (limit.rlim_cur >= wanted) return;
  limit.rlim_cur = std::min(wanted, limit.rlim_max);
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &limit), 0);
}

class HostileCallers : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    RaiseOpenFileLimit(4 * kIdleConnections + 256);
    dir_ = new TempDir("query_hostile");
    testing::WriteStore(*dir_ / "store", Catalogue());
    server_ = new ServerProcess({testing::Bin("textile-query-server"), "--db",
                                 (*dir_ / "store").string(), "--listen", "127.0.0.1:0",
                                 "--threads", "2"});
    stub_ = testing::Stub(server_->address()).release();
  }
  static void TearDownTestSuite() {
    delete stub_;
    delete server_;
    delete dir_;
  }
  void TearDown() override { ExpectServing(); }

  // A normal search: its own sample first.
  static void ExpectServing() {
    v1::SearchRequest request;
    request.set_sample_id("t002_r1");
    request.set_k(3);
    v1::SearchResponse response;
    const grpc::Status status = testing::Call(*stub_, request, &response, 30);
    ASSERT_TRUE(status.ok()) << status.error_message();
    ASSERT_EQ(response.matches_size(), 3);
    EXPECT_EQ(response.matches(0).id(), "t002_r1");
  }
  static grpc::Status Search(const v1::SearchRequest& request, v1::SearchResponse* response = nullptr) {
    v1::SearchResponse ignored;
    const grpc::Status status = testing::Call(*stub_, request, response ? response : &ignored, 60);
    EXPECT_LE(status.error_message().size(), kMaxMessage) << status.error_message().substr(0, 200);
    return status;
  }
  static grpc::Status GetSample(const std::string& id) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    v1::GetSampleRequest request;
    request.set_id(id);
    v1::Sample sample;
    const grpc::Status status = stub_->GetSample(&context, request, &sample);
    EXPECT_LE(status.error_message().size(), kMaxMessage) << status.error_message().substr(0, 200);
    return status;
  }
  // A raw polarogram/gradient query of the table's length, every value `value`.
  static v1::SearchRequest RawQuery(float value) {
    v1::SearchRequest request;
    auto* q = request.mutable_vectors()->add_vectors();
    q->set_method("polarogram");
    q->set_data("gradient");
    for (const auto& v : Catalogue()[3].vectors)
      if (v.method == features::Method::kPolarogram && v.data == features::DataType::kGradient)
        for (size_t i = 0; i < v.values.size(); ++i) q->add_values(value);
    request.set_method("polarogram");
    request.set_data("gradient");
    return request;
  }

  static TempDir* dir_;
  static ServerProcess* server_;
  static v1::QueryService::Stub* stub_;
};
TempDir* HostileCallers::dir_ = nullptr;
ServerProcess* HostileCallers::server_ = nullptr;
v1::QueryService::Stub* HostileCallers::stub_ = nullptr;

TEST_F(HostileCallers, IdsWithPathsAndNulAreNotFound) {
  const std::string nul_after = std::string("t002_r1\0../../etc/passwd", 25);
  const std::string nul_inside = std::string("t002\0_r1", 8);
  for (const std::string& id : {std::string("../t002_r1"), std::string("../../../../etc/passwd"),
                                std::string("t002_r1/.."), nul_after, nul_inside}) {
    v1::SearchRequest request;
    request.set_sample_id(id);
    EXPECT_EQ(Search(request).error_code(), grpc::StatusCode::NOT_FOUND) << id;
    EXPECT_EQ(GetSample(id).error_code(), grpc::StatusCode::NOT_FOUND) << id;
  }
  // As filters they match nothing: the search answers, with no matches.
  v1::SearchRequest request;
  request.set_sample_id("t002_r1");
  request.mutable_filter()->set_id_prefix(nul_after);
  v1::SearchResponse response;
  ASSERT_TRUE(Search(request, &response).ok());
  EXPECT_EQ(response.matches_size(), 0);
  request.clear_filter();
  request.mutable_filter()->set_class_name("../c002");
  ASSERT_TRUE(Search(request, &response).ok());
  EXPECT_EQ(response.matches_size(), 0);
}

TEST_F(HostileCallers, TwentyThousandCharacterNamesAreRefusedWithoutBeingEchoed) {
  const std::string huge(20000, 'a');
  // INVALID_ARGUMENT naming the field (a message echoing the whole name would pass gRPC's 8 KiB
  // metadata limit and reach the caller as RESOURCE_EXHAUSTED).
  const auto refused = [&](const v1::SearchRequest& request, const char* what) {
    const grpc::Status status = Search(request);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << what;
    EXPECT_EQ(status.error_message().rfind(what, 0), 0u) << status.error_message().substr(0, 200);
    EXPECT_NE(status.error_message().find("20000 characters"), std::string::npos) << what;
  };
  v1::SearchRequest request;
  request.set_sample_id(huge);
  refused(request, "sample_id");
  request.set_sample_id("t002_r1");
  request.set_query_id(huge);
  refused(request, "query_id");
  request.clear_query_id();
  request.mutable_filter()->set_class_name(huge);
  refused(request, "filter.class_name");
  request.clear_filter();
  request.mutable_filter()->set_id_prefix(huge);
  refused(request, "filter.id_prefix");
  request.clear_filter();
  request.set_method(huge);
  request.set_data("albedo");
  refused(request, "method");
  request.set_method("gabor");
  request.set_data(huge);
  refused(request, "data");
  request.clear_method();
  request.clear_data();
  request.set_fusion(huge);
  refused(request, "fusion term 0");
  request.clear_fusion();
  request.add_weights()->set_method(huge);
  refused(request, "weights[0].method");
  v1::SearchRequest raw = RawQuery(1.f);
  raw.mutable_vectors()->mutable_vectors(0)->set_method(huge);
  refused(raw, "vectors[0].method");
  EXPECT_EQ(GetSample(huge).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(HostileCallers, KOfZeroMinusOneAndABillion) {
  v1::SearchRequest request;
  request.set_sample_id("t001_r0");
  v1::SearchResponse response;
  ASSERT_TRUE(Search(request, &response).ok());
  EXPECT_EQ(response.matches_size(), 10);  // 0: the default
  request.set_k(-1);
  EXPECT_EQ(Search(request).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  request.set_k(std::numeric_limits<int32_t>::min());
  EXPECT_EQ(Search(request).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  request.set_k(1000000000);
  const grpc::Status status = Search(request);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(status.error_message().find("--max-k"), std::string::npos) << status.error_message();
  // The largest k allowed over a catalogue of 12 samples: all of them, for every mode.
  for (v1::SearchMode mode : {v1::EXACT, v1::APPROXIMATE, v1::BRUTE_FORCE}) {
    request.set_k(100000);
    request.set_mode(mode);
    ASSERT_TRUE(Search(request, &response).ok()) << mode;
    EXPECT_EQ(response.matches_size(), int(Catalogue().size())) << mode;
  }
}

TEST_F(HostileCallers, TenThousandFusionWeights) {
  // Every table named over and over: refused at the first repeat.
  v1::SearchRequest request;
  request.set_sample_id("t001_r0");
  for (int i = 0; i < 10000; ++i) {
    auto* w = request.add_weights();
    w->set_method(i % 2 ? "gabor" : "polarogram");
    w->set_data(i % 3 == 0 ? "albedo" : i % 3 == 1 ? "normal" : "gradient");
    w->set_weight(1 + i);
  }
  grpc::Status status = Search(request);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("table repeated"), std::string::npos) << status.error_message();
  // 10,000 terms none of which is a table.
  request.clear_weights();
  for (int i = 0; i < 10000; ++i) request.add_weights()->set_method("no-such-method-" + std::to_string(i));
  EXPECT_EQ(Search(request).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // A weight that is not a positive number.
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(), -1.0, 1e-320}) {
    request.clear_weights();
    auto* w = request.add_weights();
    w->set_method("gabor");
    w->set_data("albedo");
    w->set_weight(bad);
    status = Search(request);
    if (bad > 0 && bad < 1e-300) {  // a subnormal weight is still a positive number
      EXPECT_TRUE(status.ok()) << status.error_message();
      continue;
    }
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << bad;
    EXPECT_NE(status.error_message().find("not a positive number"), std::string::npos)
        << status.error_message();
  }
  // The same as text.
  request.clear_weights();
  std::string text;
  for (int i = 0; i < 10000; ++i) {
    if (i > 0) text += ',';
    text += "gabor/albedo:" + std::to_string(i + 1);
  }
  request.set_fusion(text);
  EXPECT_EQ(Search(request).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(HostileCallers, NanAndInfiniteRawVectors) {
  for (float bad : {std::nanf(""), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    v1::SearchRequest request = RawQuery(1.f);
    request.mutable_vectors()->mutable_vectors(0)->set_values(5, bad);
    const grpc::Status status = Search(request);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << bad;
    EXPECT_NE(status.error_message().find("polarogram/gradient"), std::string::npos)
        << status.error_message();
  }
  // Finite but so large that distances overflow: refused too, or answered with finite distances
  // in order; never NaN.
  for (float big : {FLT_MAX, -FLT_MAX, 1e30f}) {
    v1::SearchRequest request = RawQuery(big);
    for (v1::SearchMode mode : {v1::EXACT, v1::APPROXIMATE, v1::BRUTE_FORCE}) {
      request.set_mode(mode);
      v1::SearchResponse response;
      const grpc::Status status = Search(request, &response);
      if (!status.ok()) {
        EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << big << " " << mode;
        continue;
      }
      EXPECT_EQ(response.matches_size(), 10) << big << " " << mode;
      for (int i = 0; i < response.matches_size(); ++i) {
        EXPECT_TRUE(std::isfinite(response.matches(i).distance())) << big << " " << mode;
        if (i > 0) {
          EXPECT_LE(response.matches(i - 1).distance(), response.matches(i).distance());
        }
      }
    }
  }
}

TEST_F(HostileCallers, DeadlinesOfZeroAndAMillionSeconds) {
  v1::SearchRequest request;
  request.set_sample_id("t001_r0");
  request.set_mode(v1::BRUTE_FORCE);
  v1::SearchResponse response;
  // A deadline already past fails at the client; one of now (0 s), which gRPC rounds up to its
  // next millisecond, is either met by this small search or exceeded.
  for (auto deadline : {std::chrono::system_clock::now() - std::chrono::seconds(1),
                        std::chrono::system_clock::time_point() + std::chrono::seconds(1)}) {
    grpc::ClientContext context;
    context.set_deadline(deadline);
    EXPECT_EQ(stub_->Search(&context, request, &response).error_code(),
              grpc::StatusCode::DEADLINE_EXCEEDED);
  }
  for (int i = 0; i < 20; ++i) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now());
    const grpc::Status status = stub_->Search(&context, request, &response);
    EXPECT_TRUE(status.ok() || status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED)
        << status.error_code() << " " << status.error_message();
  }
  // 10^6 s: answered (the server's --max-call-seconds caps how long it may take).
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(1000000));
  ASSERT_TRUE(stub_->Search(&context, request, &response).ok());
  EXPECT_EQ(response.matches(0).id(), "t001_r0");
}

// Open descriptors of a process (/proc/PID/fd).
int OpenFiles(pid_t pid) {
  int n = 0;
  for ([[maybe_unused]] const auto& entry :
       std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd"))
    ++n;
  return n;
}

TEST_F(HostileCallers, FiveHundredIdleConnections) {
  const int before = OpenFiles(server_->pid());
  // Half bare TCP connections that never send a byte (not even HTTP/2's preface), half gRPC
  // channels connected (each its own subchannel) and never used.
  const std::string address = server_->address();
  const int port = std::stoi(address.substr(address.rfind(':') + 1));
  std::vector<int> sockets;
  for (int i = 0; i < kIdleConnections / 2; ++i) {
    const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    ASSERT_GE(fd, 0) << "socket " << i << ": " << std::strerror(errno);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(uint16_t(port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to), 0)
        << "connection " << i << ": " << std::strerror(errno);
    sockets.push_back(fd);
  }
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  for (int i = 0; i < kIdleConnections / 2; ++i) {
    grpc::ChannelArguments args;
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    channels.push_back(grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args));
    ASSERT_TRUE(channels.back()->WaitForConnected(std::chrono::system_clock::now() +
                                                  std::chrono::seconds(30)))
        << "channel " << i;
  }
  // The server holds them all and still answers others.
  EXPECT_GE(OpenFiles(server_->pid()) - before, kIdleConnections);
  ExpectServing();
  // A search over one of the idle channels, too.
  v1::SearchRequest request;
  request.set_sample_id("t004_r0");
  v1::SearchResponse response;
  EXPECT_TRUE(testing::Call(*v1::QueryService::NewStub(channels[kIdleConnections / 4]), request,
                            &response).ok());
  for (int fd : sockets) close(fd);
  channels.clear();
}

}  // namespace
}  // namespace textile::query
