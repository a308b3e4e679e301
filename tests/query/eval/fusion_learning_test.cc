// The catalogue's own fused ranking: fitted and cross-validated on a real store of procedural
// textures, refused where it cannot beat the generic default.
#include "query/eval/fusion_learning.h"

#include <gtest/gtest.h>

#include "query/search/fusion.h"
#include "tests/testing/feature_catalogue.h"
#include "tests/testing/temp_dir.h"

namespace textile::eval {
namespace {

using textile::testing::TempDir;

std::vector<std::string> StoredTables(const store::FeatureStore& store) {
  std::vector<std::string> out;
  for (const auto& [method, data] : store.ListFeatureTables()) out.push_back(method + "/" + data);
  return out;
}

class FusionLearning : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("fusion_learning");
    auto store = store::FeatureStore::Open(*dir_ / "store");
    textile::testing::CommitSamples(
        *store, textile::testing::ProceduralFeatureCatalogue(6, {0, 35, 80, 125, 170}, 48, 7));
    store->Flush();
    set_ = new LabelledSet(CatalogueSet(*store, StoredTables(*store), 1000));
    m_ = new DistanceMatrices(ComputeMatrices(*set_, true, {}, 1, ""));
  }
  static void TearDownTestSuite() {
    delete m_;
    delete set_;
    delete dir_;
  }
  static TempDir* dir_;
  static LabelledSet* set_;
  static DistanceMatrices* m_;
};
TempDir* FusionLearning::dir_ = nullptr;
LabelledSet* FusionLearning::set_ = nullptr;
DistanceMatrices* FusionLearning::m_ = nullptr;

std::vector<std::string> Names(const DistanceMatrices& m) {
  std::vector<std::string> out;
  for (const auto& t : m.tables) out.push_back(query::TableName(t));
  return out;
}

TEST_F(FusionLearning, TheStoresLabelledSamplesWithEveryTable) {
  EXPECT_EQ(set_->items.size(), 30u);
  EXPECT_EQ(set_->classes.size(), 6u);
  EXPECT_TRUE(set_->errors.empty());
  for (const Item& item : set_->items) EXPECT_EQ(set_->classes[item.label].substr(0, 1), "c");
}

TEST_F(FusionLearning, FitsOnTheFoldsAndScoresOnTheHeldOutSamples) {
  FusionLearningOptions options;
  options.folds = 5;
  const auto generic = query::DefaultPhotometricFusion();
  const FusionLearningReport report = LearnFusion(*set_, *m_, Names(*m_), generic, options);
  const query::CatalogueRanking& r = report.ranking;
  EXPECT_EQ(report.lines.size(), 5u);
  EXPECT_EQ(r.samples, 30);
  EXPECT_EQ(r.classes, 6);
  EXPECT_EQ(r.folds, 5);
  ASSERT_FALSE(r.entries.empty());
  int units = 0;
  for (const auto& e : r.entries) units += int(e.weight);
  EXPECT_LE(units, options.max_units);
  EXPECT_GT(r.cv_map, 0.5);
  EXPECT_LE(r.cv_map, 1.0);
  EXPECT_GT(r.generic_cv_map, 0.0);
  // The held-out score cannot beat the fit's own leave-one-out score on the samples it saw.
  const auto c = Resolve(*m_, r.entries);
  ASSERT_TRUE(c);
  EXPECT_LE(r.cv_map, MeanAp(*set_, *m_, *c, m_->median_scale) + 1e-12);
}

TEST_F(FusionLearning, APoolWithoutTheGoodTablesScoresBelowTheGeneric) {
  // Only the colour histogram of the albedo may be used: a poor ranking for rotated procedural
  // textures of random colours, below the generic photometric default on the same folds.
  FusionLearningOptions options;
  const auto generic = query::DefaultPhotometricFusion();
  const FusionLearningReport report =
      LearnFusion(*set_, *m_, {"histogram/gradient"}, generic, options);
  EXPECT_LT(report.ranking.cv_map, report.ranking.generic_cv_map);
  EXPECT_EQ(query::ToString(report.ranking.entries).substr(0, 18), "histogram/gradient");
}

TEST(FusionLearningOptions, CheckNamesTheBadField) {
  FusionLearningOptions o;
  o.folds = 1;
  try {
    o.Check();
    FAIL() << "folds = 1 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("folds"), std::string::npos) << e.what();
  }
  o = {};
  o.min_gain = -1;
  EXPECT_THROW(o.Check(), std::invalid_argument);
}

TEST(CatalogueSet, RefusesAStoreWithoutTwoUsableClasses) {
  TempDir dir("fusion_learning_one_class");
  auto store = store::FeatureStore::Open(dir / "store");
  auto samples = textile::testing::ProceduralFeatureCatalogue(2, {0, 90}, 32, 3);
  for (auto& s : samples) s.class_name = s.id == "t000_r0" ? "only" : "";
  textile::testing::CommitSamples(*store, samples);
  try {
    CatalogueSet(*store, StoredTables(*store), 100);
    FAIL() << "one labelled sample accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("class"), std::string::npos) << e.what();
  }
}

TEST(CatalogueRanking, JsonRoundTripAndBadFieldsNamed) {
  query::CatalogueRanking r;
  r.entries = query::ParseFusion("schmid/albedo:2,gabor/gradient");
  r.cv_map = 0.81;
  r.cv_p_at_1 = 0.9;
  r.generic_cv_map = 0.7;
  r.generic_cv_p_at_1 = 0.8;
  r.samples = 141;
  r.classes = 7;
  r.folds = 5;
  const query::CatalogueRanking back = query::ParseCatalogueRanking(query::ToJson(r));
  EXPECT_EQ(query::ToString(back.entries), query::ToString(r.entries));
  EXPECT_EQ(back.cv_map, r.cv_map);
  EXPECT_EQ(back.samples, 141);
  for (const char* bad : {"[]", "{\"fusion\": \"gabor/albedo\"}",
                          "{\"fusion\": 3, \"cv_map\": 1}", "not json"}) {
    EXPECT_THROW(query::ParseCatalogueRanking(bad), std::invalid_argument) << bad;
  }
  try {
    query::ParseCatalogueRanking("{\"fusion\": \"gabor/albedo\"}");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cv_map"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace textile::eval
