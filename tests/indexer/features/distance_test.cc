#include "indexer/features/distance.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "indexer/features/gabor.h"
#include "indexer/features/polarogram.h"
#include "indexer/features/wedge.h"

namespace textile::features {
namespace {

FeatureVector RandomVector(std::mt19937& rng, int size, std::optional<OrientationAxis> axis) {
  std::uniform_real_distribution<float> u(0, 1);
  FeatureVector v;
  v.method = Method::kGabor;
  for (int i = 0; i < size; ++i) v.values.push_back(u(rng));
  v.axis = axis;
  v.parts = {{v.method, 0, size, axis}};
  return v;
}

// Shifts every block of v by m bins: out(b, (k + m) mod n, j) = v(b, k, j).
FeatureVector Shifted(const FeatureVector& v, int m) {
  FeatureVector out = v;
  const OrientationAxis& a = *v.axis;
  const int block = a.length * a.stride;
  for (size_t i = 0; i < v.values.size(); ++i) {
    const int b = int(i) / block, k = (int(i) % block) / a.stride, j = int(i) % a.stride;
    out.values[b * block + ((k + m) % a.length) * a.stride + j] = v.values[i];
  }
  return out;
}

TEST(OffsetInvariantDistance, ScanAndFftAgree) {
  std::mt19937 rng(1);
  for (const OrientationAxis axis :
       {kWedgeAxis, kGaborAxis, kPolarogramAxis, OrientationAxis{6, 5, 30}}) {
    for (int trial = 0; trial < 20; ++trial) {
      const int size = axis.length * axis.stride * 3;
      const FeatureVector a = RandomVector(rng, size, axis), b = RandomVector(rng, size, axis);
      const DistanceResult scan = OffsetInvariantDistance(a, b, ShiftSearch::kScan);
      const DistanceResult fft = OffsetInvariantDistance(a, b, ShiftSearch::kFft);
      EXPECT_NEAR(scan.distance, fft.distance, 1e-5 * scan.distance);
      EXPECT_EQ(scan.shift_bins, fft.shift_bins);
      EXPECT_LE(scan.distance, EuclideanDistance(a, b) + 1e-6);
    }
  }
}

TEST(OffsetInvariantDistance, RecoversShiftAndSignConvention) {
  std::mt19937 rng(2);
  const FeatureVector b = RandomVector(rng, 60, kWedgeAxis);  // 3 blocks of 20 bins of 9 deg
  // A query whose bins moved up by 3 (a(k) = b(k - 3)) is the match turned +27 deg.
  const DistanceResult r = OffsetInvariantDistance(Shifted(b, 3), b);
  EXPECT_NEAR(r.distance, 0, 1e-5);
  EXPECT_EQ(r.shift_bins, 3);
  EXPECT_DOUBLE_EQ(r.rotation_deg, 27);
  // Shift 17 of 20 is -3 bins: -27 deg in (-90, 90].
  EXPECT_DOUBLE_EQ(OffsetInvariantDistance(Shifted(b, 17), b).rotation_deg, -27);
}

TEST(OffsetInvariantDistance, FoldsIntoHalfPeriod) {
  EXPECT_DOUBLE_EQ(ShiftToDegrees(10, kWedgeAxis), 90);  // (-90, 90]
  EXPECT_DOUBLE_EQ(ShiftToDegrees(11, kWedgeAxis), -81);
  EXPECT_DOUBLE_EQ(ShiftToDegrees(180, kPolarogramAxis), 180);  // (-180, 180]
  EXPECT_DOUBLE_EQ(ShiftToDegrees(181, kPolarogramAxis), -179);
  EXPECT_DOUBLE_EQ(ShiftToDegrees(-2, kGaborAxis), -60);
}

TEST(OffsetInvariantDistance, PartsUseTheirOwnRules) {
  std::mt19937 rng(3);
  FeatureVector a = RandomVector(rng, 40, std::nullopt);
  a.method = Method::kCombined;
  a.axis.reset();
  a.parts = {{Method::kRing, 0, 20, std::nullopt}, {Method::kWedge, 20, 20, kWedgeAxis}};
  FeatureVector b = a;
  // Shift only the wedge part of b by 5: the ring part must not be shifted.
  for (int k = 0; k < 20; ++k) b.values[20 + (k + 5) % 20] = a.values[20 + k];
  const DistanceResult r = OffsetInvariantDistance(a, b);
  EXPECT_NEAR(r.distance, 0, 1e-5);
  EXPECT_EQ(r.shift_bins, 15);  // a(k) = b(k + 5) = b(k - 15)
  EXPECT_DOUBLE_EQ(r.rotation_deg, -45);
  ASSERT_EQ(r.parts.size(), 2u);
  b.values[0] += 1;  // the ring part is compared without shifts
  EXPECT_NEAR(OffsetInvariantDistance(a, b).distance, 1, 1e-5);
}

TEST(RotationInvariantLowerBound, NeverExceedsTheDistance) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 50; ++trial) {
    const FeatureVector a = RandomVector(rng, 90, kGaborAxis),
                        b = RandomVector(rng, 90, kGaborAxis);
    const double bound = RotationInvariantLowerBound(a, b);
    EXPECT_LE(bound, OffsetInvariantDistance(a, b).distance + 1e-6);
    EXPECT_GT(bound, 0);
  }
  const FeatureVector a = RandomVector(rng, 90, kGaborAxis);
  EXPECT_NEAR(RotationInvariantLowerBound(a, Shifted(a, 4)), 0, 1e-5);  // shift-invariant
}

TEST(OffsetInvariantDistance, RejectsMismatchedVectors) {
  std::mt19937 rng(5);
  const FeatureVector a = RandomVector(rng, 60, kWedgeAxis);
  FeatureVector b = RandomVector(rng, 40, kWedgeAxis);
  EXPECT_THROW(OffsetInvariantDistance(a, b), std::invalid_argument);
  b = a;
  b.data = DataType::kNormal;
  EXPECT_THROW(OffsetInvariantDistance(a, b), std::invalid_argument);
}

}  // namespace
}  // namespace textile::features
