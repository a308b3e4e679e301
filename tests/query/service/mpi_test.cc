// mpirun -np 1, 2, 3 textile-query-server: answers equal the single process's, bit for bit.
#include <gtest/gtest.h>

#include "indexer/features/feature_vector.h"
#include "tests/testing/query_test_util.h"
#include "tests/testing/mpi_test_util.h"
#include "tests/testing/server_process.h"
#include "tests/testing/temp_dir.h"

namespace textile::query {
namespace {

using textile::testing::ServerProcess;
using textile::testing::TempDir;

std::vector<v1::SearchRequest> Requests(const std::vector<textile::testing::FeatureSample>& cat) {
  std::vector<v1::SearchRequest> out;
  for (const char* id : {"t000_r0", "t007_r2", "t013_r1"}) {
    v1::SearchRequest fused;  // default fused ranking of a stored sample
    fused.set_sample_id(id);
    fused.set_k(12);
    out.push_back(fused);
    v1::SearchRequest single = fused;  // one table, self excluded
    single.set_method("polarogram");
    single.set_data("gradient");
    single.set_exclude_self(true);
    out.push_back(single);
  }
  v1::SearchRequest weighted;
  weighted.set_sample_id("t004_r1");
  for (const auto& [method, data, w] : std::vector<std::tuple<std::string, std::string, double>>{
           {"gabor", "normal", 1.0}, {"histogram", "albedo", 0.5}}) {
    auto* e = weighted.add_weights();
    e->set_method(method);
    e->set_data(data);
    e->set_weight(w);
  }
  out.push_back(weighted);
  v1::SearchRequest raw;  // raw vectors, a class filter
  auto* q = raw.mutable_vectors()->add_vectors();
  q->set_method("wedge");
  q->set_data("albedo");
  for (const auto& v : cat[20].vectors)
    if (v.method == features::Method::kWedge && v.data == features::DataType::kAlbedo)
      q->mutable_values()->Assign(v.values.begin(), v.values.end());
  raw.set_method("wedge");
  raw.set_data("albedo");
  raw.set_k(60);
  out.push_back(raw);
  raw.mutable_filter()->set_class_name("c003");
  out.push_back(raw);
  v1::SearchRequest missing;
  missing.set_sample_id("not-stored");
  out.push_back(missing);
  return out;
}

std::vector<std::pair<grpc::Status, v1::SearchResponse>> Answers(
    const std::string& address, const std::vector<v1::SearchRequest>& requests) {
  auto stub = testing::Stub(address);
  std::vector<std::pair<grpc::Status, v1::SearchResponse>> out;
  for (const auto& r : requests) {
    v1::SearchResponse response;
    const grpc::Status status = testing::Call(*stub, r, &response);
    out.emplace_back(status, response);
  }
  return out;
}

TEST(MpiShards, OneTwoAndThreeRanksAnswerAsOneProcess) {
  TempDir dir("query_mpi");
  // 66 samples: more than 2000 pairs, so the scales draw pairs (ScalePairs) across shards.
  const auto catalogue = textile::testing::ProceduralFeatureCatalogue(22, {0, 45, 100});
  testing::WriteStore(dir / "store", catalogue);
  const std::vector<std::string> server = {testing::Bin("textile-query-server"), "--db",
                                           (dir / "store").string(), "--listen", "127.0.0.1:0",
                                           "--threads", "1",
                                           "--tables", "gabor/normal,histogram/albedo,"
                                           "polarogram/gradient,wedge/albedo,"
                                           // the photometric default (scales over all shards)
                                           // and its rotation table
                                           "mr8/albedo,schmid/albedo~centred,mr4/albedo,"
                                           "schmid/normal~centred,gabor/albedo"};
  const auto requests = Requests(catalogue);
  std::vector<std::pair<grpc::Status, v1::SearchResponse>> single;
  {
    ServerProcess process(server);
    single = Answers(process.address(), requests);
    EXPECT_EQ(process.Terminate(), 0);
  }
  ASSERT_TRUE(single[0].first.ok()) << single[0].first.error_message();
  ASSERT_EQ(single[0].second.fusion_size(), 4);  // request 0: the photometric default
  EXPECT_EQ(single[0].second.fusion(3).transform(), "centred");
  EXPECT_EQ(single.back().first.error_code(), grpc::StatusCode::NOT_FOUND);
  for (int ranks : {1, 2, 3}) {
    ServerProcess process(textile::testing::MpiRun(ranks, server));
    const auto answers = Answers(process.address(), requests);
    for (size_t i = 0; i < requests.size(); ++i) {
      const std::string what = std::to_string(ranks) + " ranks, request " + std::to_string(i);
      EXPECT_EQ(answers[i].first.error_code(), single[i].first.error_code()) << what;
      testing::ExpectSameMatches(answers[i].second, single[i].second, what);
      EXPECT_EQ(answers[i].second.snapshot(), single[i].second.snapshot()) << what;
    }
    auto stub = testing::Stub(process.address());
    grpc::ClientContext context;
    v1::StatsResponse stats;
    ASSERT_TRUE(stub->Stats(&context, v1::StatsRequest(), &stats).ok());
    EXPECT_EQ(stats.ranks(), ranks);
    EXPECT_EQ(stats.samples(), int64_t(catalogue.size()));
    // SIGTERM to rank 0: it drains, tells the other ranks to stop, and every rank exits 0.
    const pid_t rank0 = process.ChildWithEnvironment("OMPI_COMM_WORLD_RANK", "0");
    ASSERT_GT(rank0, 0);
    EXPECT_EQ(process.TerminateChild(rank0), 0) << process.Stderr();
  }
}

}  // namespace
}  // namespace textile::query
