// The server started for real on loopback port 0: answers, errors, health, reflection, limits,
// deadlines and SIGTERM.
#include <signal.h>

#include <future>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "indexer/features/distance.h"
#include "query/ranking/fusion_defaults.h"
#include "proto/grpc_health.grpc.pb.h"
#include "grpc_reflection_client.grpc.pb.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/query_test_util.h"
#include "tests/testing/read_file.h"
#include "tests/testing/server_process.h"
#include "tests/testing/temp_dir.h"

namespace textile::query {
namespace {

using textile::testing::FeatureSample;
using textile::testing::ServerProcess;
using textile::testing::TempDir;

const std::vector<FeatureSample>& Catalogue() {
  static const auto samples = textile::testing::ProceduralFeatureCatalogue(12, {0, 40, 110});
  return samples;
}

class Server : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("query_server");
    testing::WriteStore(*dir_ / "store", Catalogue());
    server_ = new ServerProcess({testing::Bin("textile-query-server"), "--db",
                                 (*dir_ / "store").string(), "--listen", "127.0.0.1:0",
                                 "--threads", "2", "--max-request-bytes", "4000000"});
  }
  static void TearDownTestSuite() {
    delete server_;
    delete dir_;
  }
  static TempDir* dir_;
  static ServerProcess* server_;
};
TempDir* Server::dir_ = nullptr;
ServerProcess* Server::server_ = nullptr;

TEST_F(Server, PrintsTheRealPort) {
  EXPECT_EQ(server_->address().rfind("127.0.0.1:", 0), 0u);
  EXPECT_NE(server_->address(), "127.0.0.1:0");
}

TEST_F(Server, StoredQueryEqualsBruteForceAndTheDefinition) {
  auto stub = testing::Stub(server_->address());
  for (const char* id : {"t003_r1", "t010_r0"}) {
    v1::SearchRequest request;
    request.set_sample_id(id);
    request.set_method("gabor");
    request.set_data("normal");
    request.set_k(8);
    v1::SearchResponse exact, brute;
    ASSERT_TRUE(testing::Call(*stub, request, &exact).ok());
    request.set_mode(v1::BRUTE_FORCE);
    ASSERT_TRUE(testing::Call(*stub, request, &brute).ok());
    testing::ExpectSameMatches(exact, brute, id);
    // The definition, in this process: every sample, the features library's distance.
    const features::FeatureVector* query = nullptr;
    std::vector<std::pair<double, std::string>> all;
    for (const auto& s : Catalogue())
      for (const auto& v : s.vectors)
        if (v.method == features::Method::kGabor && v.data == features::DataType::kNormal &&
            s.id == id)
          query = &v;
    for (const auto& s : Catalogue())
      for (const auto& v : s.vectors)
        if (v.method == features::Method::kGabor && v.data == features::DataType::kNormal)
          all.emplace_back(features::OffsetInvariantDistance(*query, v).distance, s.id);
    std::sort(all.begin(), all.end());
    for (int i = 0; i < exact.matches_size(); ++i) {
      EXPECT_EQ(exact.matches(i).id(), all[i].second);
      EXPECT_EQ(exact.matches(i).distance(), all[i].first);
    }
    EXPECT_EQ(exact.matches(0).id(), id);
    EXPECT_EQ(exact.method(), "gabor");
    EXPECT_EQ(exact.query_id(), id);
  }
}

TEST_F(Server, FusedByDefaultWithPerMethodDistances) {
  auto stub = testing::Stub(server_->address());
  v1::SearchRequest request;
  request.set_sample_id("t005_r2");
  request.set_exclude_self(true);
  v1::SearchResponse response;
  ASSERT_TRUE(testing::Call(*stub, request, &response).ok());
  EXPECT_EQ(response.method(), "fused");
  ASSERT_EQ(response.matches_size(), 10);
  // A stored photometric sample against a photometric catalogue: the photometric default.
  ASSERT_EQ(response.fusion_size(), int(DefaultPhotometricFusion().size()));
  for (int i = 0; i < response.fusion_size(); ++i) {
    const FusionEntry& e = DefaultPhotometricFusion()[i];
    EXPECT_EQ(response.fusion(i).method(), features::ToString(e.method));
    EXPECT_EQ(response.fusion(i).data(), features::ToString(e.data));
    EXPECT_EQ(response.fusion(i).transform(), e.transform == Transform::kNone ? "" : ToString(e.transform));
    EXPECT_EQ(response.fusion(i).weight(), e.weight);
  }
  for (const auto& m : response.matches()) {
    EXPECT_NE(m.id(), "t005_r2");
    EXPECT_EQ(m.method_distances_size(), response.fusion_size());
    double sum = 0;
    for (int i = 0; i < m.method_distances_size(); ++i)
      sum += response.fusion(i).weight() / response.fusion(i).scale() * m.method_distances(i).distance();
    EXPECT_NEAR(m.distance(), sum, 1e-9 * sum);
  }
  // The same texture's other captures lead.
  EXPECT_EQ(response.matches(0).class_name(), "c005");
  v1::SearchResponse brute;
  request.set_mode(v1::BRUTE_FORCE);
  ASSERT_TRUE(testing::Call(*stub, request, &brute).ok());
  testing::ExpectSameMatches(response, brute, "fused");
}

TEST_F(Server, FusionGivenAsTextOrWeights) {
  auto stub = testing::Stub(server_->address());
  v1::SearchRequest request;
  request.set_sample_id("t003_r1");
  request.set_fusion("gabor/albedo,leung_malik/albedo~centred:2");
  v1::SearchResponse text;
  ASSERT_TRUE(testing::Call(*stub, request, &text).ok());
  ASSERT_EQ(text.fusion_size(), 2);
  EXPECT_EQ(text.fusion(1).transform(), "centred");
  EXPECT_EQ(text.fusion(1).weight(), 2);
  EXPECT_EQ(text.matches(0).rotation_deg(), text.matches(0).method_distances(0).rotation_deg());
  request.clear_fusion();
  auto* a = request.add_weights();
  a->set_method("gabor");
  a->set_data("albedo");  // weight unset: 1
  auto* b = request.add_weights();
  b->set_method("leung_malik");
  b->set_data("albedo");
  b->set_transform("centred");
  b->set_weight(2);
  v1::SearchResponse weights;
  ASSERT_TRUE(testing::Call(*stub, request, &weights).ok());
  testing::ExpectSameMatches(text, weights, "fusion text and weights");
  // Bad fusions: the term and the cause named.
  for (const char* bad : {"ring/albedo~sqrt", "gabor/albedo:-1", "gabor/albedo,gabor/albedo",
                          "gabor/nope"}) {
    v1::SearchRequest r;
    r.set_sample_id("t003_r1");
    r.set_fusion(bad);
    grpc::ClientContext c;
    v1::SearchResponse out;
    const grpc::Status status = stub->Search(&c, r, &out);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << bad;
    EXPECT_NE(status.error_message().find("fusion term"), std::string::npos) << status.error_message();
  }
}

TEST_F(Server, RawVectorsAndFilters) {
  auto stub = testing::Stub(server_->address());
  v1::SearchRequest request;
  auto* q = request.mutable_vectors()->add_vectors();
  q->set_method("polarogram");
  q->set_data("gradient");
  for (const auto& v : Catalogue()[7].vectors)
    if (v.method == features::Method::kPolarogram && v.data == features::DataType::kGradient)
      q->mutable_values()->Assign(v.values.begin(), v.values.end());
  request.set_method("polarogram");
  request.set_data("gradient");
  request.set_k(3);
  request.mutable_filter()->set_class_name("c004");
  v1::SearchResponse response;
  ASSERT_TRUE(testing::Call(*stub, request, &response).ok());
  ASSERT_EQ(response.matches_size(), 3);
  for (const auto& m : response.matches()) EXPECT_EQ(m.class_name(), "c004");
  request.clear_filter();
  request.mutable_filter()->set_id_prefix("t01");
  ASSERT_TRUE(testing::Call(*stub, request, &response).ok());
  for (const auto& m : response.matches()) EXPECT_EQ(m.id().rfind("t01", 0), 0u);
}

TEST_F(Server, BadRequestsGetClearStatusesAndTheServerKeepsServing) {
  auto stub = testing::Stub(server_->address());
  v1::SearchResponse response;
  v1::SearchRequest request;
  // No query at all.
  grpc::Status s = testing::Call(*stub, request, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // Unknown id.
  request.set_sample_id("no-such-sample");
  s = testing::Call(*stub, request, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(s.error_message().find("no-such-sample"), std::string::npos);
  // Bad method and data names: the message names the valid ones.
  request.set_sample_id("t000_r0");
  request.set_method("gaborr");
  request.set_data("normal");
  s = testing::Call(*stub, request, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  for (const char* name : {"gaborr", "histogram", "gabor", "polarogram", "combined"})
    EXPECT_NE(s.error_message().find(name), std::string::npos) << s.error_message();
  request.set_method("gabor");
  request.set_data("bump");
  s = testing::Call(*stub, request, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  for (const char* name : {"albedo", "normal", "gradient"})
    EXPECT_NE(s.error_message().find(name), std::string::npos) << s.error_message();
  request.set_method("gabor");
  request.clear_data();
  EXPECT_EQ(testing::Call(*stub, request, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // Negative k, k over the limit.
  request.set_data("normal");
  request.set_k(-1);
  EXPECT_EQ(testing::Call(*stub, request, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  request.set_k(1 << 30);
  EXPECT_EQ(testing::Call(*stub, request, &response).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  // A vector of the wrong length; an image that is not one; a request over the size limit.
  v1::SearchRequest vectors;
  auto* q = vectors.mutable_vectors()->add_vectors();
  q->set_method("gabor");
  q->set_data("normal");
  q->add_values(1.f);
  EXPECT_EQ(testing::Call(*stub, vectors, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  v1::SearchRequest image;
  image.set_image("definitely not a PNG");
  EXPECT_EQ(testing::Call(*stub, image, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  image.set_image(std::string(5000000, 'x'));
  EXPECT_EQ(testing::Call(*stub, image, &response).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  // A decompression bomb: a real 6000 x 6000 PNG of ~100 KB that decodes to 36 Mpx, above
  // --max-upload-pixels (32 Mi): refused from its header, before any pixel is allocated; so is a
  // capture whose images together hold more.
  std::vector<uchar> png;
  cv::imencode(".png", cv::Mat(6000, 6000, CV_8UC3, cv::Scalar(90, 120, 200)), png);
  ASSERT_LT(png.size(), 1000000u);
  image.set_image(std::string(png.begin(), png.end()));
  s = testing::Call(*stub, image, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(s.error_message().find("--max-upload-pixels"), std::string::npos) << s.error_message();
  cv::imencode(".png", cv::Mat(3500, 3500, CV_16UC3, cv::Scalar(900, 1200, 2000)), png);
  v1::SearchRequest bombs;
  for (int i = 0; i < 3; ++i) {
    bombs.mutable_capture()->add_images(std::string(png.begin(), png.end()));
    bombs.mutable_capture()->add_lights()->set_z(1);
  }
  EXPECT_EQ(testing::Call(*stub, bombs, &response).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  // A capture with mismatched images and lights.
  v1::SearchRequest capture;
  capture.mutable_capture()->add_images("x");
  EXPECT_EQ(testing::Call(*stub, capture, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // Still serving.
  request.set_k(5);
  ASSERT_TRUE(testing::Call(*stub, request, &response).ok());
  EXPECT_EQ(response.matches_size(), 5);
}

// Uploads refused from their headers (io::CheckImageHeader) before anything is decoded, each
// naming the request field: the server goes on answering.
TEST_F(Server, ImageBombsAreRefusedFromTheirHeaders) {
  auto stub = testing::Stub(server_->address());
  const std::filesystem::path corpus =
      std::filesystem::path(TEXTILE_SOURCE_DIR) / "tests/fuzz/corpus/sample_image";
  v1::SearchResponse response;
  v1::SearchRequest image;
  image.set_image(textile::testing::ReadFile(corpus / "bits146.tif"));
  grpc::Status s = testing::Call(*stub, image, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("image field image declares 146 bits per sample"),
            std::string::npos)
      << s.error_message();
  image.set_image(textile::testing::ReadFile(corpus / "grey_20000_header.png"));
  s = testing::Call(*stub, image, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(s.error_message().find("declares 20000 x 20000 PNG"), std::string::npos);
  EXPECT_NE(s.error_message().find("--max-image-pixels"), std::string::npos) << s.error_message();
  std::vector<uchar> bmp;
  cv::imencode(".bmp", cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)), bmp);
  image.set_image(std::string(bmp.begin(), bmp.end()));
  s = testing::Call(*stub, image, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("is not a PNG, TIFF or JPEG image"), std::string::npos)
      << s.error_message();
  // A capture whose second image differs in size from the first.
  v1::SearchRequest capture;
  for (const char* name : {"grey8.png", "rgb16.png", "grey8.png"}) {
    capture.mutable_capture()->add_images(textile::testing::ReadFile(corpus / name));
    capture.mutable_capture()->add_lights()->set_z(1);
  }
  s = testing::Call(*stub, capture, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("field capture.images[1] declares 2 x 2 PNG"), std::string::npos)
      << s.error_message();
  v1::SearchRequest stored;
  stored.set_sample_id("t000_r0");
  EXPECT_TRUE(testing::Call(*stub, stored, &response).ok());
}

TEST_F(Server, ExpiredDeadlineStopsTheSearch) {
  auto stub = testing::Stub(server_->address());
  v1::SearchRequest request;
  request.set_sample_id("t001_r0");
  request.set_mode(v1::BRUTE_FORCE);
  request.set_k(5);
  v1::SearchResponse response;
  EXPECT_EQ(testing::Call(*stub, request, &response, 0.000001).error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);
  ASSERT_TRUE(testing::Call(*stub, request, &response).ok());
}

TEST_F(Server, HealthReflectionAndInformation) {
  auto channel = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
  auto health = grpc::health::v1::Health::NewStub(channel);
  for (const char* service : {"", "textile.v1.QueryService"}) {
    grpc::ClientContext context;
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(service);
    grpc::health::v1::HealthCheckResponse response;
    ASSERT_TRUE(health->Check(&context, request, &response).ok());
    EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING) << service;
  }
  auto reflection = grpc::reflection::v1alpha::ServerReflection::NewStub(channel);
  grpc::ClientContext context;
  auto stream = reflection->ServerReflectionInfo(&context);
  grpc::reflection::v1alpha::ServerReflectionRequest list;
  list.set_list_services("");
  ASSERT_TRUE(stream->Write(list));
  grpc::reflection::v1alpha::ServerReflectionResponse services;
  ASSERT_TRUE(stream->Read(&services));
  std::set<std::string> names;
  for (const auto& s : services.list_services_response().service()) names.insert(s.name());
  EXPECT_TRUE(names.count("textile.v1.QueryService"));
  EXPECT_TRUE(names.count("grpc.health.v1.Health"));
  stream->WritesDone();

  auto stub = v1::QueryService::NewStub(channel);
  {
    grpc::ClientContext c;
    v1::ListMethodsResponse methods;
    ASSERT_TRUE(stub->ListMethods(&c, v1::ListMethodsRequest(), &methods).ok());
    EXPECT_EQ(methods.methods_size(), 12);
    EXPECT_EQ(methods.data_types_size(), 3);
    EXPECT_EQ(methods.tables_size(), 40);  // 36 stored, 4 transformed for the defaults
    EXPECT_EQ(methods.tables(0).vectors(), int64_t(Catalogue().size()));
    ASSERT_EQ(methods.default_fusion_size(), 4);  // photometric catalogue
    EXPECT_EQ(methods.default_fusion(0).method(), "mr8");
    EXPECT_EQ(methods.default_fusion(1).transform(), "centred");
    ASSERT_EQ(methods.plain_image_fusion_size(), 4);
    EXPECT_EQ(methods.plain_image_fusion(1).method(), "clbp");
    EXPECT_EQ(methods.plain_image_fusion(1).weight(), 2);
    EXPECT_EQ(methods.plain_image_fusion(2).method(), "histogram");
    EXPECT_EQ(methods.plain_image_fusion(2).transform(), "sqrt");
    for (const auto& w : methods.default_fusion()) EXPECT_GT(w.scale(), 0);
  }
  {
    grpc::ClientContext c;
    v1::GetSampleRequest request;
    request.set_id("t002_r1");
    v1::Sample sample;
    ASSERT_TRUE(stub->GetSample(&c, request, &sample).ok());
    EXPECT_EQ(sample.class_name(), "c002");
    EXPECT_EQ(sample.tables_size(), 36);  // 12 methods x 3 data types
    grpc::ClientContext missing;
    request.set_id("nope");
    EXPECT_EQ(stub->GetSample(&missing, request, &sample).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    grpc::ClientContext c;
    v1::StatsResponse stats;
    ASSERT_TRUE(stub->Stats(&c, v1::StatsRequest(), &stats).ok());
    EXPECT_EQ(stats.samples(), int64_t(Catalogue().size()));
    EXPECT_GT(stats.resident_bytes(), 0);
    EXPECT_GT(stats.bytes_per_sample(), 1000);
    EXPECT_EQ(stats.ranks(), 1);
  }
}

TEST(ServerLifecycle, SigtermDrainsCallsInFlightAndExitsZero) {
  TempDir dir("query_sigterm");
  testing::WriteStore(dir / "store", Catalogue());
  ServerProcess server({testing::Bin("textile-query-server"), "--db", (dir / "store").string(),
                        "--listen", "127.0.0.1:0", "--threads", "1"});
  auto stub = testing::Stub(server.address());
  // Brute-force fused searches over every table keep the one worker busy while SIGTERM lands.
  auto calls = testing::StartBruteForceSearches(*stub, "t000_r0", 4);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(server.Terminate(), 0) << server.Stderr();
  for (auto& call : calls) EXPECT_TRUE(call.get().ok());
  EXPECT_NE(server.Stderr().find("draining"), std::string::npos);
}

TEST(ServerLifecycle, RefusesAMissingStoreAndABadAddress) {
  TempDir dir("query_refuse");
  EXPECT_THROW(ServerProcess({testing::Bin("textile-query-server"), "--db",
                              (dir / "missing").string(), "--listen", "127.0.0.1:0"}, 30),
               std::runtime_error);
  testing::WriteStore(dir / "store", {Catalogue()[0], Catalogue()[1]});
  EXPECT_THROW(ServerProcess({testing::Bin("textile-query-server"), "--db",
                              (dir / "store").string(), "--listen", "127.0.0.1:99999"}, 30),
               std::runtime_error);
}

TEST(ServerLifecycle, RefusesBadOptionsNamingTheField) {
  TempDir dir("query_bad_options");
  testing::WriteStore(dir / "store", {Catalogue()[0], Catalogue()[1]});
  const std::string db = (dir / "store").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--threads", "0"}, "ServiceOptions.threads = 0: must be at least 1"},
      {{"--max-k", "0"}, "ServiceOptions.limits.max_k = 0"},
      {{"--projection-dims", "0"}, "ClusterIndexOptions.projection_dims = 0"},
      {{"--catch-up-interval", "-1"}, "MpiOptions.catch_up_interval_s = -1"},
  };
  for (const auto& [flags, message] : cases) {
    std::vector<std::string> argv = {testing::Bin("textile-query-server"), "--db", db, "--listen",
                                     "127.0.0.1:0"};
    argv.insert(argv.end(), flags.begin(), flags.end());
    const auto r = textile::testing::RunCommand(argv);
    EXPECT_TRUE(textile::testing::ExitedWith(r, 2)) << flags[0] << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace textile::query
