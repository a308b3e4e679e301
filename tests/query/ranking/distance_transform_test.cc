#include "query/ranking/distance_transform.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "indexer/features/distance.h"

namespace textile::query {
namespace {

using features::DataType;
using features::FeatureVector;
using features::Method;

// A wedge-like vector on one channel: one axis of `values.size()` bins of 9 deg.
FeatureVector Directional(std::vector<float> values) {
  FeatureVector v;
  v.data = DataType::kGradient;
  v.method = Method::kWedge;
  v.values = std::move(values);
  v.axis = features::OrientationAxis{int(v.values.size()), 1, 9.0};
  v.parts = {{Method::kWedge, 0, int(v.values.size()), v.axis}};
  return v;
}

TEST(DistanceTransform, CentredRemovesEachChannelsMean) {
  FeatureVector v;
  v.data = DataType::kAlbedo;  // 3 channels of 2 values
  v.method = Method::kRing;
  v.values = {1, 3, 10, 20, -4, -4};
  v.parts = {{Method::kRing, 0, 6, std::nullopt}};
  const FeatureVector c = Apply(Transform::kCentred, v);
  EXPECT_EQ(c.values, (std::vector<float>{-1, 1, -5, 5, 0, 0}));
  // A gain per channel (log energies + log g_c) leaves the centred vector as it was.
  FeatureVector gained = v;
  const float log_gain[3] = {0.5f, -2.f, 7.f};
  for (int i = 0; i < 6; ++i) gained.values[i] += log_gain[i / 2];
  EXPECT_EQ(Apply(Transform::kCentred, gained).values, c.values);
  EXPECT_GT(features::EuclideanDistance(gained, v), 1.0);
}

// Centring keeps the offset rule: a circularly shifted copy is still at distance 0 with the
// same shift.
TEST(DistanceTransform, CentredCommutesWithShifts) {
  const std::vector<float> a = {5, 1, 2, 8, 3, 3, 0, 4};
  std::vector<float> b(a.size());
  for (size_t k = 0; k < a.size(); ++k) b[(k + 3) % a.size()] = a[k] + 2.5f;  // turned + gain
  const FeatureVector fa = Apply(Transform::kCentred, Directional(a));
  const FeatureVector fb = Apply(Transform::kCentred, Directional(b));
  const features::DistanceResult r = features::OffsetInvariantDistance(fb, fa);
  EXPECT_NEAR(r.distance, 0, 1e-5);
  EXPECT_EQ(r.shift_bins, 3);
  EXPECT_GT(features::OffsetInvariantDistance(Directional(b), Directional(a)).distance, 1.0);
}

// "combined": every log-energy part is centred, its histogram part is left alone.
TEST(DistanceTransform, CentredSkipsTheHistogramPartOfCombined) {
  FeatureVector v;
  v.data = DataType::kGradient;
  v.method = Method::kCombined;
  v.values = {0.5f, 0.5f, 2, 4, 6};
  v.parts = {{Method::kHistogram, 0, 2, std::nullopt}, {Method::kRing, 2, 3, std::nullopt}};
  EXPECT_EQ(Apply(Transform::kCentred, v).values, (std::vector<float>{0.5f, 0.5f, -2, 0, 2}));
}

// Square roots of bin fractions: the Euclidean distance is sqrt(2) x the Hellinger distance.
TEST(DistanceTransform, SqrtGivesHellinger) {
  FeatureVector p;
  p.data = DataType::kGradient;
  p.method = Method::kHistogram;
  p.values = {0.25f, 0.75f, 0.f};
  p.parts = {{Method::kHistogram, 0, 3, std::nullopt}};
  FeatureVector q = p;
  q.values = {0.f, 0.25f, 0.75f};
  const FeatureVector sp = Apply(Transform::kSqrt, p), sq = Apply(Transform::kSqrt, q);
  EXPECT_FLOAT_EQ(sp.values[0], 0.5f);
  EXPECT_FLOAT_EQ(sp.values[1], std::sqrt(0.75f));
  // Hellinger^2 = 1 - sum sqrt(p q) = 1 - sqrt(0.75 * 0.25).
  const double hellinger = std::sqrt(1 - std::sqrt(0.75 * 0.25));
  EXPECT_NEAR(features::EuclideanDistance(sp, sq), std::sqrt(2.0) * hellinger, 1e-6);
}

TEST(DistanceTransform, NamesAndApplicability) {
  for (Transform t : {Transform::kNone, Transform::kCentred, Transform::kSqrt})
    EXPECT_EQ(ParseTransform(ToString(t)), t);
  try {
    ParseTransform("log");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("centred"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(Applicable(Transform::kCentred, Method::kHistogram));
  // lbp and clbp hold square-rooted bin fractions already: neither transform applies.
  for (Method m : {Method::kLbp, Method::kClbp}) {
    EXPECT_FALSE(Applicable(Transform::kCentred, m));
    EXPECT_FALSE(Applicable(Transform::kSqrt, m));
    EXPECT_TRUE(Applicable(Transform::kNone, m));
  }
  EXPECT_TRUE(Applicable(Transform::kCentred, Method::kCombined));
  EXPECT_FALSE(Applicable(Transform::kSqrt, Method::kGabor));
  EXPECT_TRUE(Applicable(Transform::kNone, Method::kHistogram));
  EXPECT_THROW(Apply(Transform::kSqrt, Directional({1, 2})), std::invalid_argument);
  const FeatureVector v = Directional({1, 2, 4});
  EXPECT_EQ(Apply(Transform::kNone, v).values, v.values);
}

}  // namespace
}  // namespace textile::query
