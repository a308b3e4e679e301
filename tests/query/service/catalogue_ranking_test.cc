// The catalogue's own default ranking, end to end: `textile-store learn-fusion` fits it on a
// real store while a real server follows that store, the server ranks default searches with it
// and says so (ListMethods, Stats), and `--reset` brings back the generic default.
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/command_runner.h"
#include "tests/testing/query_test_util.h"
#include "tests/testing/server_process.h"
#include "tests/testing/temp_dir.h"

namespace textile::query {
namespace {

using textile::testing::ExitedWith;
using textile::testing::RunCommand;
using textile::testing::ServerProcess;
using textile::testing::TempDir;

v1::ListMethodsResponse Methods(v1::QueryService::Stub& stub) {
  grpc::ClientContext context;
  v1::ListMethodsResponse out;
  EXPECT_TRUE(stub.ListMethods(&context, v1::ListMethodsRequest(), &out).ok());
  return out;
}

// Polls ListMethods until its default ranking source is `source` (up to 60 s on a loaded
// machine; the server catches up every 0.2 s).
v1::ListMethodsResponse WaitForSource(v1::QueryService::Stub& stub, const std::string& source) {
  v1::ListMethodsResponse m = Methods(stub);
  for (int i = 0; i < 600 && m.default_fusion_source() != source; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    m = Methods(stub);
  }
  return m;
}

std::string FusionText(const google::protobuf::RepeatedPtrField<v1::FusionWeight>& weights) {
  std::string out;
  for (const auto& w : weights) {
    if (!out.empty()) out += ",";
    out += w.method() + "/" + w.data() + (w.transform().empty() ? "" : "~" + w.transform()) +
           ":" + std::to_string(int(w.weight()));
  }
  return out;
}

TEST(CatalogueRanking, LearnedOnTheStoreServedAsTheDefaultAndReset) {
  TempDir dir("catalogue_ranking");
  const auto store = (dir / "store").string();
  testing::WriteStore(store, textile::testing::ProceduralFeatureCatalogue(8, {0, 50, 100, 150}));
  ServerProcess server({testing::Bin("textile-query-server"), "--db", store, "--listen",
                        "127.0.0.1:0", "--catch-up-interval", "0.2"});
  auto stub = testing::Stub(server.address());
  const v1::ListMethodsResponse before = Methods(*stub);
  EXPECT_EQ(before.default_fusion_source(), "generic");

  // A dry run stores nothing; the real run stores the fit when it is not below the generic.
  const auto dry = RunCommand({testing::Bin("textile-store"), "learn-fusion", "--db", store,
                               "--dry-run", "--json"});
  ASSERT_TRUE(dry.exit_code == 0 || dry.exit_code == 1) << dry.Describe() << dry.err;
  EXPECT_FALSE(nlohmann::json::parse(dry.out).at("stored").get<bool>());
  const auto run = RunCommand({testing::Bin("textile-store"), "learn-fusion", "--db", store,
                               "--json", "--folds", "4"});
  const nlohmann::json fit = nlohmann::json::parse(run.out);
  ASSERT_EQ(fit.at("folds_detail").size(), 4u) << run.out;
  const bool stored = fit.at("stored").get<bool>();
  EXPECT_EQ(run.exit_code, stored ? 0 : 1) << run.err;
  EXPECT_EQ(stored, fit.at("cv_map").get<double>() >= fit.at("generic_cv_map").get<double>());
  ASSERT_TRUE(stored) << "the fit scored below the generic default on this catalogue: " << run.out;

  const v1::ListMethodsResponse after = WaitForSource(*stub, "catalogue");
  ASSERT_EQ(after.default_fusion_source(), "catalogue");
  EXPECT_EQ(after.default_fusion_cv_map(), fit.at("cv_map").get<double>());
  EXPECT_EQ(after.generic_fusion_cv_map(), fit.at("generic_cv_map").get<double>());
  EXPECT_EQ(FusionText(after.default_fusion()), fit.at("fusion").get<std::string>());
  {
    grpc::ClientContext context;
    v1::StatsResponse stats;
    ASSERT_TRUE(stub->Stats(&context, v1::StatsRequest(), &stats).ok());
    EXPECT_EQ(stats.default_fusion_source(), "catalogue");
    EXPECT_EQ(FusionText(stats.default_fusion()), fit.at("fusion").get<std::string>());
  }
  // A default search ranks exactly as the learned fusion named explicitly.
  v1::SearchRequest by_default;
  by_default.set_sample_id("t005_r2");
  by_default.set_k(10);
  v1::SearchResponse d, named;
  ASSERT_TRUE(testing::Call(*stub, by_default, &d).ok());
  v1::SearchRequest explicit_fusion = by_default;
  explicit_fusion.set_fusion(fit.at("fusion").get<std::string>());
  ASSERT_TRUE(testing::Call(*stub, explicit_fusion, &named).ok());
  testing::ExpectSameMatches(d, named, "default = learned fusion");

  ASSERT_TRUE(ExitedWith(RunCommand({testing::Bin("textile-store"), "learn-fusion", "--db", store,
                                     "--reset"}),
                         0));
  const v1::ListMethodsResponse reset = WaitForSource(*stub, "generic");
  EXPECT_EQ(reset.default_fusion_source(), "generic");
  EXPECT_EQ(FusionText(reset.default_fusion()), FusionText(before.default_fusion()));
  EXPECT_EQ(server.Terminate(), 0);
}

}  // namespace
}  // namespace textile::query
