// textile-fusion-study end to end on a small textile-synth catalogue: its per-table and fused
// scores must equal a ranking computed here from the same samples with the libraries.
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "indexer/features/distance.h"
#include "indexer/features/feature_extractor.h"
#include "indexer/io/catalogue.h"
#include "indexer/photometric/surface_from_path.h"
#include "query/ranking/distance_transform.h"
#include "query/ranking/fusion_defaults.h"
#include "query/eval/retrieval_metrics.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/temp_dir.h"

namespace textile::query {
namespace {

namespace fs = std::filesystem;
const fs::path kBin = fs::path(TEXTILE_BINARY_DIR) / "bin";

class FusionStudyTool : public ::testing::Test {
 protected:
  textile::testing::CommandResult RunTool(const std::vector<std::string>& args) {
    return textile::testing::RunCommand(args);
  }
  textile::testing::TempDir dir_{"fusion_study"};
};

// Rankings of the catalogue, all against all, for a fusion computed with the libraries.
RetrievalScores Independent(const std::vector<std::vector<features::FeatureVector>>& features,
                            const std::vector<std::string>& classes,
                            std::span<const FusionEntry> entries) {
  const size_t n = features.size();
  std::vector<std::vector<features::FeatureVector>> tables(entries.size());
  std::vector<double> scales;
  for (size_t e = 0; e < entries.size(); ++e) {
    for (const auto& sample : features)
      for (const features::FeatureVector& v : sample)
        if (v.method == entries[e].method && v.data == entries[e].data)
          tables[e].push_back(Apply(entries[e].transform, v));
    EXPECT_EQ(tables[e].size(), n) << TableName(entries[e]);
    scales.push_back(DistanceScale(tables[e]));
  }
  std::vector<JudgedRanking> rankings;
  for (size_t q = 0; q < n; ++q) {
    std::vector<double> row(n);
    for (size_t g = 0; g < n; ++g) {
      std::vector<double> d;
      for (size_t e = 0; e < entries.size(); ++e)
        d.push_back(features::OffsetInvariantDistance(tables[e][q], tables[e][g]).distance);
      row[g] = FusedDistance(entries, d, scales);
    }
    std::vector<std::string> ranked;
    for (int g : RankByDistance(row, int(q))) ranked.push_back(classes[g]);
    rankings.push_back(Judge(classes[q], ranked));
  }
  return Score(rankings);
}

TEST_F(FusionStudyTool, ScoresEqualAnIndependentRanking) {
  const fs::path cat = dir_ / "cat";
  ASSERT_TRUE(textile::testing::ExitedWith(
      RunTool({(kBin / "textile-synth").string(), "--out", cat.string(), "--size", "48", "--classes",
           "3", "--rotations", "0,90", "--random-rotations", "1", "--lights", "4", "--seed", "3",
           "-q"}),
      0));
  const fs::path json_path = dir_ / "study.json";
  ASSERT_TRUE(textile::testing::ExitedWith(
      RunTool({(kBin / "textile-fusion-study").string(), "--catalogue",
           (cat / "manifest.jsonl").string(), "--threads", "2", "--greedy-units", "1", "--json",
           json_path.string()}),
      0));
  const nlohmann::json study = nlohmann::json::parse(std::ifstream(json_path));
  EXPECT_EQ(study["default_albedo"], ToString(DefaultAlbedoFusion()));
  ASSERT_EQ(study["sets"].size(), 1u);
  const nlohmann::json& set = study["sets"][0];
  EXPECT_EQ(set["queries"], 9);
  EXPECT_EQ(set["gallery"], 9);
  // Per data type: 12 stored tables, 9 centred (the log-energy methods), 1 sqrt (histogram).
  EXPECT_EQ(set["tables"].size(), 66u);

  // The same samples through the libraries.
  const io::Catalogue catalogue = io::ReadCatalogue(cat / "manifest.jsonl");
  ASSERT_EQ(catalogue.entries.size(), 9u);
  const features::FeatureExtractor extractor;
  std::vector<std::vector<features::FeatureVector>> features;
  std::vector<std::string> classes;
  for (const io::CatalogueEntry& e : catalogue.entries) {
    features.push_back(extractor.Extract(photometric::SurfaceFromPath(e.path, e.id)));
    classes.push_back(e.class_name);
  }
  std::map<std::string, nlohmann::json> tables, fused;
  for (const auto& t : set["tables"]) tables[t["table"]] = t;
  for (const auto& f : set["fused"]) fused[f["name"].get<std::string>() + "/" +
                                           f["scale"].get<std::string>()] = f;
  for (const char* spec : {"gabor/albedo", "ring/normal~centred", "histogram/gradient~sqrt"}) {
    const std::vector<FusionEntry> one = ParseFusion(spec);
    const RetrievalScores r = Independent(features, classes, one);
    ASSERT_TRUE(tables.count(spec)) << spec;
    EXPECT_NEAR(tables[spec]["p_at_1"].get<double>(), r.p_at_1, 1e-12) << spec;
    EXPECT_NEAR(tables[spec]["map"].get<double>(), r.map, 1e-12) << spec;
  }
  const RetrievalScores d = Independent(features, classes, DefaultPhotometricFusion());
  ASSERT_TRUE(fused.count("default_photometric/median"));
  EXPECT_NEAR(fused["default_photometric/median"]["map"].get<double>(), d.map, 1e-12);
  EXPECT_NEAR(fused["default_photometric/median"]["p_at_1"].get<double>(), d.p_at_1, 1e-12);
  EXPECT_EQ(fused["default_photometric/median"]["fusion"], ToString(DefaultPhotometricFusion()));
  // The selection rule's choice (one unit: the best single table) is reported with its weights.
  ASSERT_TRUE(fused.count("chosen_on:cat/median"));
  EXPECT_EQ(fused["chosen_on:cat/median"]["entries"].size(), 1u);
}

TEST_F(FusionStudyTool, BadArgumentsAndUnlabelledSamplesAreNamed) {
  const std::string tool = (kBin / "textile-fusion-study").string();
  const auto bad_weight = RunTool({tool, "--catalogue", "x.jsonl", "--fuse", "gabor/albedo:zero"});
  EXPECT_TRUE(textile::testing::ExitedWith(bad_weight, 2));
  EXPECT_NE(bad_weight.err.find("gabor/albedo:zero"), std::string::npos) << bad_weight.err;
  std::ofstream(dir_ / "m.jsonl") << R"({"id": "s1", "path": "nowhere.png"})" << "\n";
  const auto unlabelled = RunTool({tool, "--catalogue", (dir_ / "m.jsonl").string()});
  EXPECT_TRUE(textile::testing::ExitedWith(unlabelled, 2));
  EXPECT_NE(unlabelled.err.find("sample 's1': no class"), std::string::npos) << unlabelled.err;
}

}  // namespace
}  // namespace textile::query
