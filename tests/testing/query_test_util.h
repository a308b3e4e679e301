#pragma once

#include <chrono>
#include <future>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "indexer/store/feature_store.h"
#include "proto/textile/v1/query.grpc.pb.h"
#include "tests/testing/feature_catalogue.h"

namespace textile::query::testing {

inline std::string Bin(const std::string& name) {
  return std::string(TEXTILE_BINARY_DIR) + "/bin/" + name;
}

// A feature store holding `samples`, written and closed (as textile-index leaves one).
inline void WriteStore(const std::filesystem::path& dir,
                       const std::vector<textile::testing::FeatureSample>& samples) {
  auto store = store::FeatureStore::Open(dir);
  textile::testing::CommitSamples(*store, samples);
  store->Flush();
}

inline std::unique_ptr<v1::QueryService::Stub> Stub(const std::string& address) {
  return v1::QueryService::NewStub(
      grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
}

inline grpc::Status Call(v1::QueryService::Stub& stub, const v1::SearchRequest& request,
                         v1::SearchResponse* response, double deadline_s = 60) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(int64_t(deadline_s * 1000)));
  return stub.Search(&context, request, response);
}

// n brute-force fused searches for `id` over every table (slow enough to keep a worker busy),
// all started at once on their own threads; their statuses.
inline std::vector<std::future<grpc::Status>> StartBruteForceSearches(v1::QueryService::Stub& stub,
                                                                      const std::string& id, int n) {
  std::vector<std::future<grpc::Status>> calls;
  for (int i = 0; i < n; ++i)
    calls.push_back(std::async(std::launch::async, [&stub, id] {
      v1::SearchRequest request;
      request.set_sample_id(id);
      request.set_mode(v1::BRUTE_FORCE);
      v1::SearchResponse response;
      return Call(stub, request, &response);
    }));
  return calls;
}

// Same matches: ids, classes, distances and rotations bit for bit, per-method distances too.
inline void ExpectSameMatches(const v1::SearchResponse& a, const v1::SearchResponse& b,
                              const std::string& what) {
  ASSERT_EQ(a.matches_size(), b.matches_size()) << what;
  for (int i = 0; i < a.matches_size(); ++i) {
    const v1::Match &x = a.matches(i), &y = b.matches(i);
    EXPECT_EQ(x.id(), y.id()) << what << " rank " << i;
    EXPECT_EQ(x.class_name(), y.class_name()) << what << " rank " << i;
    EXPECT_EQ(x.distance(), y.distance()) << what << " rank " << i;
    EXPECT_EQ(x.rotation_deg(), y.rotation_deg()) << what << " rank " << i;
    ASSERT_EQ(x.method_distances_size(), y.method_distances_size()) << what;
    for (int m = 0; m < x.method_distances_size(); ++m)
      EXPECT_EQ(x.method_distances(m).distance(), y.method_distances(m).distance()) << what;
  }
}

}  // namespace textile::query::testing
