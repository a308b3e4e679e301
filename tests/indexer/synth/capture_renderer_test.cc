#include "indexer/synth/capture_renderer.h"

#include <cmath>

#include <gtest/gtest.h>

namespace textile::synth {
namespace {

// A flat (or uniformly tilted) surface with constant albedo.
GroundTruth Plane(int size, double p, double q, double albedo) {
  GroundTruth gt;
  gt.height = cv::Mat(size, size, CV_32FC1);
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) gt.height.at<float>(r, c) = static_cast<float>(p * c - q * r);
  const double norm = std::sqrt(p * p + q * q + 1);
  gt.normal = cv::Mat(size, size, CV_32FC3, cv::Scalar(-p / norm, -q / norm, 1 / norm));
  gt.albedo = cv::Mat(size, size, CV_32FC3, cv::Scalar::all(albedo));
  return gt;
}

// A vertical wall of `h` px standing on flat ground at column `col` (width 2) when `vertical`,
// else a horizontal one at row `col`.
GroundTruth Ridge(int size, int col, double h, bool vertical) {
  GroundTruth gt = Plane(size, 0, 0, 0.5);
  if (vertical)
    gt.height.colRange(col, col + 2).setTo(h);
  else
    gt.height.rowRange(col, col + 2).setTo(h);
  return gt;
}

TEST(SynthRender, LambertOnPlanes) {
  RenderOptions options;
  const Light l = LightFromTiltSlant(0, 60);
  auto images = RenderCaptures(Plane(8, 0, 0, 0.5), {l}, options);
  ASSERT_EQ(images.size(), 1u);
  ASSERT_EQ(images[0].type(), CV_32FC3);
  EXPECT_NEAR(images[0].at<cv::Vec3f>(3, 3)[1], 0.5 * 0.5, 1e-6);
  // A plane rising to the right (p = 1) faces left: lit from the left, dark from the right.
  const GroundTruth slope = Plane(8, 1, 0, 0.6);
  Light from_left = LightFromTiltSlant(180, 45);
  from_left.intensity = cv::Vec3d(1, 0.5, 0.25);
  images = RenderCaptures(slope, {from_left, LightFromTiltSlant(0, 60)}, options);
  const double n_dot_l = (std::sqrt(0.5) * 1 + std::sqrt(0.5)) / std::sqrt(2.0);
  EXPECT_NEAR(images[0].at<cv::Vec3f>(4, 4)[0], 0.6 * n_dot_l, 1e-6);
  EXPECT_NEAR(images[0].at<cv::Vec3f>(4, 4)[2], 0.6 * 0.25 * n_dot_l, 1e-6);
  EXPECT_EQ(images[1].at<cv::Vec3f>(4, 4)[0], 0.0f);  // attached shadow: n . l < 0
}

TEST(SynthRender, ShadowFallsAwayFromTheLightWithLengthHTanSlant) {
  // Light from +x (tilt 0) at slant 45: a 4 px wall shadows 4 px of ground to its left.
  const cv::Mat v = CastShadowVisibility(Ridge(32, 16, 4, true).height,
                                         LightFromTiltSlant(0, 45).direction, false);
  int left = 0, right = 0;
  for (int c = 0; c < 32; ++c) {
    if (v.at<unsigned char>(10, c) == 0) (c < 16 ? left : right)++;
  }
  EXPECT_NEAR(left, 4, 1);
  EXPECT_EQ(right, 0);
  // Light from +y (tilt 90, towards row 0): the shadow falls below the wall (larger rows).
  const cv::Mat h = CastShadowVisibility(Ridge(32, 10, 3, false).height,
                                         LightFromTiltSlant(90, 60).direction, false);
  int above = 0, below = 0;
  for (int r = 0; r < 32; ++r)
    if (h.at<unsigned char>(r, 5) == 0) (r < 10 ? above : below)++;
  EXPECT_EQ(above, 0);
  EXPECT_NEAR(below, 3 * std::tan(CV_PI / 3), 1);
}

TEST(SynthRender, PeriodicTilesWrapShadows) {
  // The wall at column 1 shadows columns 30, 31 across the left border when the tile repeats.
  GroundTruth gt = Ridge(32, 1, 3, true);
  const cv::Vec3d l = LightFromTiltSlant(0, 45).direction;
  EXPECT_EQ(CastShadowVisibility(gt.height, l, false).at<unsigned char>(5, 31), 255);
  EXPECT_EQ(CastShadowVisibility(gt.height, l, true).at<unsigned char>(5, 31), 0);
}

TEST(SynthRender, CastShadowsOnlyDarkenAndGrowWithSlant) {
  const GroundTruth gt = GenerateSurface(RandomTextileSpec(Weave::kTwill31, 9), 64, 64, 15);
  RenderOptions on, off;
  off.cast_shadows = false;
  std::vector<double> fractions;
  for (double slant : {30.0, 50.0, 60.0, 70.0, 80.0}) {
    const std::vector<Light> lights = {LightFromTiltSlant(33, slant)};
    RenderStats stats;
    const cv::Mat shadowed = RenderCaptures(gt, lights, on, &stats)[0];
    const cv::Mat lit = RenderCaptures(gt, lights, off)[0];
    const cv::Mat diff = shadowed - lit;
    double worst_brightening;
    cv::minMaxLoc(diff.reshape(1), nullptr, &worst_brightening);
    EXPECT_LE(worst_brightening, 0.0) << slant;
    if (!fractions.empty()) {
      EXPECT_GE(stats.shadowed_fraction[0], fractions.back()) << slant;
    }
    fractions.push_back(stats.shadowed_fraction[0]);
  }
  // Measured for this twill: none up to 50 deg, then 5%, 23%, 48%.
  EXPECT_GT(fractions[3], fractions[2] + 0.05);
  EXPECT_GT(fractions[4], fractions[3] + 0.05);
  EXPECT_GT(fractions[4], 0.3);
}

TEST(SynthRender, NoiseHasTheRequestedSigmaAndSeed) {
  RenderOptions options;
  options.noise_sigma = 0.01;
  options.noise_seed = 4;
  const GroundTruth gt = Plane(128, 0, 0, 0.5);
  const std::vector<Light> lights = {LightFromTiltSlant(0, 30)};
  const cv::Mat a = RenderCaptures(gt, lights, options)[0],
                b = RenderCaptures(gt, lights, options)[0];
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a.reshape(1), mean, stddev);
  EXPECT_NEAR(stddev[0], 0.01, 0.0005);
  EXPECT_NEAR(mean[0], 0.5 * std::cos(CV_PI / 6), 0.0005);
  options.noise_seed = 5;
  EXPECT_GT(cv::norm(RenderCaptures(gt, lights, options)[0], a, cv::NORM_INF), 0.01);
  // Shot noise grows with brightness: var = I / full_well.
  options.noise_sigma = 0;
  options.full_well = 1000;
  cv::meanStdDev(RenderCaptures(gt, lights, options)[0].reshape(1), mean, stddev);
  EXPECT_NEAR(stddev[0], std::sqrt(0.5 * std::cos(CV_PI / 6) / 1000), 0.002);
}

TEST(SynthRender, SpecularLobeBrightensNearTheMirrorDirection) {
  const GroundTruth gt = Plane(8, 0, 0, 0.3);
  const std::vector<Light> lights = {LightFromTiltSlant(0, 10), LightFromTiltSlant(0, 70)};
  RenderOptions lambert, phong, ts;
  phong.specular = ts.specular = 0.2;
  ts.specular_model = SpecularModel::kTorranceSparrow;
  const auto base = RenderCaptures(gt, lights, lambert);
  for (const RenderOptions& o : {phong, ts}) {
    const auto shiny = RenderCaptures(gt, lights, o);
    const double near_mirror = shiny[0].at<cv::Vec3f>(2, 2)[0] - base[0].at<cv::Vec3f>(2, 2)[0];
    const double far = shiny[1].at<cv::Vec3f>(2, 2)[0] - base[1].at<cv::Vec3f>(2, 2)[0];
    EXPECT_GT(near_mirror, 0.01) << ToString(o.specular_model);
    EXPECT_GT(near_mirror, 5 * far) << ToString(o.specular_model);
  }
  EXPECT_EQ(ParseSpecularModel("torrance-sparrow"), SpecularModel::kTorranceSparrow);
  EXPECT_THROW(ParseSpecularModel("mirror"), std::invalid_argument);
}

TEST(SynthRender, ReportsSaturation) {
  RenderOptions options;
  options.albedo_scale = 2.5;
  RenderStats stats;
  const auto images =
      RenderCaptures(Plane(8, 0, 0, 0.5), {LightFromTiltSlant(0, 30)}, options, &stats);
  EXPECT_DOUBLE_EQ(stats.max_saturated_fraction(), 1.0);
  EXPECT_EQ(images[0].at<cv::Vec3f>(1, 1)[0], 1.0f);  // clipped like a sensor
  options.albedo_scale = 1;
  RenderCaptures(Plane(8, 0, 0, 0.5), {LightFromTiltSlant(0, 30)}, options, &stats);
  EXPECT_DOUBLE_EQ(stats.max_saturated_fraction(), 0.0);
}

}  // namespace
}  // namespace textile::synth
