#include "indexer/synth/heightfield.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/testing/synth_test_util.h"

namespace textile::synth {
namespace {

using testing::NormalVsHeightErrors;
using testing::Percentile;

// Bounds on |dh - integral of p| per two-pixel step, px (see GradientResiduals).
// Measured over 12 seeds x all weaves: 99th percentile <= 0.012 px with the defaults.
constexpr double kMedianResidual = 0.005;
constexpr double kP99Residual = 0.025;

// An 8 px twill whose whole repeat (jitter cycle 8 yarns) is 64 px.
TextileSpec PeriodicTwill() {
  TextileSpec spec = RandomTextileSpec(Weave::kTwill22, 7);
  spec.warp_spacing = spec.weft_spacing = 8;
  spec.warp_colours = {cv::Vec3f(0.7f, 0.2f, 0.1f)};
  spec.weft_colours = {cv::Vec3f(0.2f, 0.3f, 0.6f), cv::Vec3f(0.6f, 0.6f, 0.5f)};
  spec.jitter_cycle = 8;
  return spec;
}

TEST(SynthSurface, RepeatOfPeriodicTwillIs64Pixels) {
  const cv::Size2d repeat = PeriodicTwill().RepeatPixels();
  EXPECT_DOUBLE_EQ(repeat.width, 64);
  EXPECT_DOUBLE_EQ(repeat.height, 64);
}

class SynthSurfaceWeaves : public ::testing::TestWithParam<std::tuple<Weave, double>> {};

TEST_P(SynthSurfaceWeaves, NormalsAreUnitAndMatchHeightDifferences) {
  const auto [weave, rotation] = GetParam();
  const GroundTruth gt = GenerateSurface(RandomTextileSpec(weave, 3), 96, 80, rotation);
  ASSERT_EQ(gt.height.size(), cv::Size(96, 80));
  for (int r = 0; r < gt.normal.rows; ++r)
    for (int c = 0; c < gt.normal.cols; ++c) {
      const cv::Vec3f n = gt.normal.at<cv::Vec3f>(r, c);
      ASSERT_NEAR(cv::norm(n), 1.0, 1e-5);
      ASSERT_GT(n[2], 0);
      // n = normalize(-p, -q, 1) with the stored gradients.
      ASSERT_NEAR(-n[0] / n[2], gt.p.at<float>(r, c), 1e-4);
      ASSERT_NEAR(-n[1] / n[2], gt.q.at<float>(r, c), 1e-4);
    }
  // Central differences only approximate the derivative: yarns 8-12 px apart are resolved by a
  // few pixels, so normals from them are a few degrees off (measured over 12 seeds x all weaves:
  // median <= 2.4, 90th percentile <= 4.0 deg with the default 0.7 px PSF; ~3x more without).
  const std::vector<double> errors = NormalVsHeightErrors(gt.height, gt.normal);
  EXPECT_LT(Percentile(errors, 0.5), 4.0) << ToString(weave);
  EXPECT_LT(Percentile(errors, 0.9), 6.5) << ToString(weave);
  // The exact relation: the height difference over two pixels is the integral of the gradient.
  const std::vector<double> residuals = testing::GradientResiduals(gt.height, gt.p, gt.q);
  EXPECT_LT(Percentile(residuals, 0.5), kMedianResidual) << ToString(weave);
  EXPECT_LT(Percentile(residuals, 0.99), kP99Residual) << ToString(weave);
  // Real relief: slopes of tens of degrees, not a flat map.
  std::vector<double> slopes_deg;
  for (int r = 0; r < gt.normal.rows; ++r)
    for (int c = 0; c < gt.normal.cols; ++c)
      slopes_deg.push_back(std::acos(gt.normal.at<cv::Vec3f>(r, c)[2]) * 180 / M_PI);
  EXPECT_GT(Percentile(slopes_deg, 0.9), 20.0) << ToString(weave);
  double h_min, h_max;
  cv::minMaxLoc(gt.height, &h_min, &h_max);
  EXPECT_GT(h_max - h_min, 1.5);
  double a_min, a_max;
  cv::minMaxLoc(gt.albedo.reshape(1), &a_min, &a_max);
  EXPECT_GE(a_min, 0.0);
  EXPECT_LE(a_max, 1.0);
}

INSTANTIATE_TEST_SUITE_P(WeavesAndRotations, SynthSurfaceWeaves,
                         ::testing::Combine(::testing::ValuesIn(AllWeaves()),
                                            ::testing::Values(0.0, 37.0)),
                         [](const auto& info) {
                           return ToString(std::get<0>(info.param)) + "_" +
                                  std::to_string(int(std::get<1>(info.param)));
                         });

TEST(SynthSurface, SameSpecGivesSameMaps) {
  const TextileSpec spec = RandomTextileSpec(Weave::kSatin5, 11);
  const GroundTruth a = GenerateSurface(spec, 40, 40, 12.5),
                    b = GenerateSurface(spec, 40, 40, 12.5);
  EXPECT_EQ(cv::norm(a.height, b.height, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.albedo, b.albedo, cv::NORM_INF), 0);
  TextileSpec other = spec;
  other.seed = 12;
  EXPECT_GT(cv::norm(GenerateSurface(other, 40, 40, 12.5).height, a.height, cv::NORM_INF), 0.01);
}

TEST(SynthSurface, TileIsPeriodicAtRotationZero) {
  const TextileSpec spec = PeriodicTwill();
  const GroundTruth wide = GenerateSurface(spec, 128, 64, 0);
  EXPECT_TRUE(wide.periodic);
  // Shifting by one repeat gives the same maps.
  EXPECT_LT(cv::norm(wide.height.colRange(0, 64), wide.height.colRange(64, 128), cv::NORM_INF),
            1e-5);
  EXPECT_LT(cv::norm(wide.albedo.colRange(0, 64), wide.albedo.colRange(64, 128), cv::NORM_INF),
            1e-5);
  // The wrap-around seam is as smooth as the interior: the jump from the last column to the
  // first is a normal neighbour difference.
  const GroundTruth tile = GenerateSurface(spec, 64, 64, 0);
  EXPECT_TRUE(tile.periodic);
  cv::Mat seam = tile.height.col(63) - tile.height.col(0),
          inner = tile.height.col(31) - tile.height.col(32);
  double max_step;
  cv::minMaxLoc(cv::abs(tile.height.colRange(1, 64) - tile.height.colRange(0, 63)), nullptr,
                &max_step);
  EXPECT_LE(cv::norm(seam, cv::NORM_INF), max_step + 1e-6);
  EXPECT_FALSE(GenerateSurface(spec, 60, 64, 0).periodic);
  EXPECT_FALSE(GenerateSurface(spec, 64, 64, 10).periodic);
}

TEST(SynthSurface, FitToTileMakesAnyTextilePeriodic) {
  for (Weave weave : AllWeaves()) {
    const TextileSpec spec = RandomTextileSpec(weave, 21);
    const TextileSpec fitted = FitToTile(spec, 128, 96);
    const GroundTruth gt = GenerateSurface(fitted, 128, 96, 0);
    EXPECT_TRUE(gt.periodic) << ToString(weave);
    // The far border continues into the near one: the step across the seam is no larger than
    // the steps inside.
    double inner;
    cv::minMaxLoc(cv::abs(gt.height.colRange(1, 128) - gt.height.colRange(0, 127)), nullptr,
                  &inner);
    EXPECT_LE(cv::norm(gt.height.col(127) - gt.height.col(0), cv::NORM_INF), inner + 1e-6);
    // The yarns keep roughly their size.
    EXPECT_NEAR(fitted.warp_spacing / spec.warp_spacing, 1.0, 0.35) << ToString(weave);
    EXPECT_NEAR(fitted.weft_spacing / spec.weft_spacing, 1.0, 0.35) << ToString(weave);
  }
}

TEST(SynthSurface, QuarterTurnEqualsRotatedImage) {
  const TextileSpec spec = PeriodicTwill();
  const GroundTruth g0 = GenerateSurface(spec, 64, 64, 0), g90 = GenerateSurface(spec, 64, 64, 90);
  cv::Mat rotated;
  cv::rotate(g0.height, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  EXPECT_LT(cv::norm(rotated, g90.height, cv::NORM_INF), 1e-4);
  cv::rotate(g0.albedo, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  EXPECT_LT(cv::norm(rotated, g90.albedo, cv::NORM_INF), 1e-4);
  // Normals turn with the surface: (n_x, n_y) -> (-n_y, n_x).
  cv::rotate(g0.normal, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  double worst = 0;
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) {
      const cv::Vec3f a = rotated.at<cv::Vec3f>(r, c), b = g90.normal.at<cv::Vec3f>(r, c);
      worst = std::max(worst, cv::norm(cv::Vec3f(-a[1], a[0], a[2]) - b));
    }
  EXPECT_LT(worst, 1e-3);
  // And a 30 degree turn is really different.
  EXPECT_GT(cv::norm(GenerateSurface(spec, 64, 64, 30).height, g0.height, cv::NORM_INF), 1.0);
}

TEST(SynthSurface, SupersamplingSmoothsRotatedEdges) {
  // Area sampling: with more sub-samples the central-difference normals agree better.
  const TextileSpec spec = RandomTextileSpec(Weave::kBasket2, 5);
  SurfaceOptions one, four;
  one.supersampling = 1;
  four.supersampling = 4;
  const GroundTruth a = GenerateSurface(spec, 64, 64, 23, one),
                    b = GenerateSurface(spec, 64, 64, 23, four);
  EXPECT_LT(Percentile(NormalVsHeightErrors(b.height, b.normal), 0.9),
            Percentile(NormalVsHeightErrors(a.height, a.normal), 0.9));
}

TEST(SynthSurface, ContinuousModelHasYarnsAboveTheGround) {
  TextileSpec spec = PeriodicTwill();
  const WovenSurface surface(spec);
  cv::Vec3d albedo;
  // The centre of a crossing is on a yarn top, well above the floor between yarns.
  const double crossing = surface.Evaluate(4, 4, &albedo);
  const double gap = surface.Height(0, 0);  // corner of four yarns: the ground
  EXPECT_GT(crossing - gap, 0.5 * spec.thickness * 8);
  spec.thickness = -1;
  EXPECT_THROW(WovenSurface{spec}, std::invalid_argument);
}

}  // namespace
}  // namespace textile::synth
