#include "query/ranking/fusion_defaults.h"

#include <algorithm>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "indexer/features/distance.h"

namespace textile::query {
namespace {

using features::DataType;
using features::FeatureVector;
using features::Method;

// A non-directional two-element vector (plain Euclidean distance).
FeatureVector Vec(std::string id, float x, float y) {
  FeatureVector v;
  v.id = std::move(id);
  v.data = DataType::kGradient;
  v.method = Method::kRing;
  v.values = {x, y};
  v.parts = {{Method::kRing, 0, 2, std::nullopt}};
  return v;
}

// Three vectors, all three pairs: distances 3 (a-b), 4 (a-c), 5 (b-c); median 4.
TEST(FusionDefaults, ScaleIsTheMedianPairDistance) {
  const std::vector<FeatureVector> table = {Vec("a", 0, 0), Vec("b", 3, 0), Vec("c", 0, 4)};
  EXPECT_DOUBLE_EQ(DistanceScale(table), 4.0);
  std::vector<const FeatureVector*> ptrs = {&table[2], &table[0], &table[1]};
  std::vector<double> d = SampledPairDistances(ptrs);
  std::sort(d.begin(), d.end());
  EXPECT_EQ(d, (std::vector<double>{3, 4, 5}));
  // An even count of pairs: the median is the mean of the middle two.
  const std::vector<FeatureVector> four = {Vec("a", 0, 0), Vec("b", 3, 0), Vec("c", 0, 4),
                                           Vec("d", 1, 0)};
  // Pairs: ab 3, ac 4, ad 1, bc 5, bd 2, cd sqrt(17) = 4.12; sorted 1 2 3 4 4.12 5 -> 3.5.
  EXPECT_DOUBLE_EQ(DistanceScale(four), 3.5);
}

// Sampled (more pairs than the budget): the same scale whatever the input order, as a sharded
// or reloaded service needs, and a different seed draws other pairs.
TEST(FusionDefaults, SampledScaleIgnoresLoadOrder) {
  std::mt19937 rng(5);
  std::normal_distribution<float> gauss;
  std::vector<FeatureVector> table;
  for (int i = 0; i < 200; ++i) {
    const float x = gauss(rng), y = gauss(rng);
    table.push_back(Vec(std::to_string(i), x, y));
  }
  const double scale = DistanceScale(table, 500);
  std::shuffle(table.begin(), table.end(), rng);
  EXPECT_EQ(DistanceScale(table, 500), scale);
  EXPECT_EQ(SampledPairDistances(std::vector<const FeatureVector*>{&table[0], &table[1]}, 500)
                .size(),
            1u);
  EXPECT_NE(DistanceScale(table, 500, kScaleSeed + 1), scale);
  // Two 2-D standard normals: the difference has sigma sqrt(2) per axis, its length a Rayleigh
  // variable with median sqrt(2) * sqrt(2 ln 2) = 1.665.
  EXPECT_NEAR(scale, 1.665, 0.15);
}

TEST(FusionDefaults, DegenerateTablesFallBack) {
  EXPECT_EQ(DistanceScale(std::vector<FeatureVector>{Vec("a", 1, 1)}), 1.0);
  EXPECT_EQ(DistanceScale(std::vector<FeatureVector>{}), 1.0);
  // Four copies and one other: 6 zero pairs and 4 pairs at 3, median 0 -> mean 1.2.
  const std::vector<FeatureVector> dup = {Vec("a", 0, 0), Vec("b", 0, 0), Vec("c", 0, 0),
                                          Vec("d", 0, 0), Vec("e", 3, 0)};
  EXPECT_DOUBLE_EQ(DistanceScale(dup), 1.2);
  const std::vector<FeatureVector> same = {Vec("a", 2, 2), Vec("b", 2, 2)};
  EXPECT_EQ(DistanceScale(same), 1.0);
}

TEST(FusionDefaults, FusedDistanceIsTheWeightedSumOfScaledDistances) {
  const FusionEntry entries[] = {{Method::kGabor, DataType::kAlbedo, Transform::kNone, 2.0},
                                 {Method::kRing, DataType::kNormal, Transform::kCentred, 1.0}};
  const double d[] = {3.0, 4.0}, s[] = {1.5, 2.0};
  EXPECT_DOUBLE_EQ(FusedDistance(entries, d, s), 2 * 3.0 / 1.5 + 4.0 / 2.0);
  const double short_d[] = {3.0};
  EXPECT_THROW(FusedDistance(entries, short_d, s), std::invalid_argument);
  const double zero_s[] = {1.0, 0.0};
  EXPECT_THROW(FusedDistance(entries, d, zero_s), std::invalid_argument);
}

// The albedo default must be computable for plain images (albedo data only), and the default
// for a comparison follows the data types both sides have.
TEST(FusionDefaults, DefaultsFollowTheAvailableData) {
  ASSERT_FALSE(DefaultAlbedoFusion().empty());
  for (const FusionEntry& e : DefaultAlbedoFusion()) {
    EXPECT_EQ(e.data, DataType::kAlbedo) << features::ToString(e.method);
    EXPECT_GT(e.weight, 0);
  }
  for (const FusionEntry& e : DefaultPhotometricFusion()) EXPECT_GT(e.weight, 0);
  const DataType albedo[] = {DataType::kAlbedo};
  EXPECT_EQ(DefaultFusion(albedo).data(), DefaultAlbedoFusion().data());
  const DataType all[] = {DataType::kAlbedo, DataType::kNormal, DataType::kGradient};
  EXPECT_EQ(DefaultFusion(all).data(), DefaultPhotometricFusion().data());
}

TEST(FusionDefaults, ParseFusionReadsTablesTransformsAndWeights) {
  const std::vector<FusionEntry> e = ParseFusion("gabor/albedo,leung_malik/normal~centred:2.5");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].method, Method::kGabor);
  EXPECT_EQ(e[0].data, DataType::kAlbedo);
  EXPECT_EQ(e[0].transform, Transform::kNone);
  EXPECT_EQ(e[0].weight, 1.0);
  EXPECT_EQ(e[1].method, Method::kLeungMalik);
  EXPECT_EQ(e[1].data, DataType::kNormal);
  EXPECT_EQ(e[1].transform, Transform::kCentred);
  EXPECT_EQ(e[1].weight, 2.5);
  EXPECT_EQ(ToString(e), "gabor/albedo:1,leung_malik/normal~centred:2.5");
  EXPECT_EQ(TableName(e[1]), "leung_malik/normal~centred");
  for (const FusionEntry& d : DefaultPhotometricFusion())
    EXPECT_EQ(TableName(ParseFusion(TableName(d))[0]), TableName(d));
  for (const char* bad : {"gabor", "gabor/albedo:0", "gabor/albedo:x", "gabor/albedo:-1",
                          "histogram/albedo~centred", "gabor/albedo~sqrt", "gabor/albedo,gabor/albedo:2",
                          "fur/albedo", "gabor/skin", "gabor/albedo~log", "", "gabor/albedo,"}) {
    EXPECT_THROW(ParseFusion(bad), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace textile::query
