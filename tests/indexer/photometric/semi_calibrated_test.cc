#include "indexer/photometric/semi_calibrated.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "indexer/io/diligent_format.h"
#include "indexer/io/npy.h"
#include "indexer/photometric/normal_error.h"
#include "tests/testing/synthetic_capture.h"

namespace textile::photometric {
namespace {

using textile::testing::Capture;
using textile::testing::CaptureOptions;
using textile::testing::Heightfield;
using textile::testing::RingOfLights;

// A capture under uneven RGB intensities that the sample does not record (all ones).
struct Hidden {
  PhotometricSample sample;
  std::vector<cv::Vec3d> truth;
};

Hidden HideIntensities(const CaptureOptions& options, double spread) {
  Heightfield field;
  std::vector<cv::Vec3d> lights = RingOfLights(8, 30);
  for (const cv::Vec3d& l : RingOfLights(8, 55, 32)) lights.push_back(l);
  Hidden h{Capture(field, lights, options), {}};
  cv::RNG rng(11);
  for (cv::Mat& image : h.sample.images) {
    const cv::Vec3d e(rng.uniform(1 - spread, 1 + spread), rng.uniform(1 - spread, 1 + spread),
                      rng.uniform(1 - spread, 1 + spread));
    image = image.mul(cv::Scalar(e[0], e[1], e[2]));
    h.truth.push_back(e);
  }
  return h;
}

// Largest relative error of `estimate` against `truth`, both scaled to mean 1 per channel.
double WorstRelativeError(const std::vector<cv::Vec3d>& estimate, const std::vector<cv::Vec3d>& truth) {
  cv::Vec3d me(0, 0, 0), mt(0, 0, 0);
  for (size_t i = 0; i < truth.size(); ++i) me += estimate[i], mt += truth[i];
  double worst = 0;
  for (size_t i = 0; i < truth.size(); ++i)
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(estimate[i][c] / me[c] / (truth[i][c] / mt[c]) - 1));
  return worst;
}

TEST(SemiCalibrated, RecoversHiddenIntensitiesOfALambertianCapture) {
  const Hidden h = HideIntensities({}, 0.3);
  PsOptions options;
  options.method = PsMethod::kRobust;
  const PsResult r = SolveSemiCalibrated(h.sample, options);
  ASSERT_EQ(r.estimated_intensities.size(), h.truth.size());
  EXPECT_LT(WorstRelativeError(r.estimated_intensities, h.truth), 0.005);
  EXPECT_LT(MeanAngularErrorDeg(r.normal, Heightfield{}.NormalMap(), h.sample.mask), 0.2);
  EXPECT_GE(r.intensity_rounds, 1);
}

TEST(SemiCalibrated, RobustToCastShadowsHighlightsAndNoise) {
  CaptureOptions capture;
  capture.cast_shadows = true;
  capture.specular = 0.3;
  capture.noise_sigma = 0.003;
  const Hidden h = HideIntensities(capture, 0.3);
  PsOptions options;
  options.method = PsMethod::kRobust;
  const PsResult estimated = SolveSemiCalibrated(h.sample, options);
  EXPECT_LT(WorstRelativeError(estimated.estimated_intensities, h.truth), 0.03);
  // Within 1 deg of the solve that is told the intensities.
  PhotometricSample told = h.sample;
  told.light_intensities = h.truth;
  const PsResult calibrated = SolvePhotometricStereo(told, options);
  const cv::Mat truth = Heightfield{}.NormalMap();
  EXPECT_LT(MeanAngularErrorDeg(estimated.normal, truth, h.sample.mask),
            MeanAngularErrorDeg(calibrated.normal, truth, h.sample.mask) + 1.0);
}

TEST(SemiCalibrated, KeepsTheMeanOfTheGivenIntensitiesPerChannel) {
  Hidden h = HideIntensities({}, 0.3);
  h.sample.light_intensities.assign(h.sample.num_lights(), cv::Vec3d(2, 3, 4));
  for (cv::Mat& image : h.sample.images) image = image.mul(cv::Scalar(2, 3, 4));
  const PsResult r = SolveSemiCalibrated(h.sample, PsOptions{});
  cv::Vec3d mean(0, 0, 0);
  for (const cv::Vec3d& e : r.estimated_intensities) mean += e / h.sample.num_lights();
  EXPECT_NEAR(mean[0], 2, 1e-6);
  EXPECT_NEAR(mean[1], 3, 1e-6);
  EXPECT_NEAR(mean[2], 4, 1e-6);
}

// DiLiGenT ball with light_intensities.txt hidden (ones): within 0.5 deg of the calibrated
// robust solve. Skipped without ../shared/data/diligent.
TEST(SemiCalibrated, DiligentBallWithoutIntensities) {
  const std::filesystem::path dir = "../shared/data/diligent/ballPNG";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << dir << " absent";
  PhotometricSample sample = io::ReadPhotometricSample(dir, "ball");
  const cv::Mat truth = io::ReadNpy(dir / "normal_gt.npy");
  PsOptions options;
  options.method = PsMethod::kRobust;
  const double calibrated =
      MeanAngularErrorDeg(SolvePhotometricStereo(sample, options).normal, truth, sample.mask);
  const std::vector<cv::Vec3d> given = sample.light_intensities;
  sample.light_intensities.assign(sample.num_lights(), cv::Vec3d(1, 1, 1));
  const PsResult estimated = SolveSemiCalibrated(sample, options);
  EXPECT_LT(MeanAngularErrorDeg(estimated.normal, truth, sample.mask), calibrated + 0.5);
  EXPECT_LT(WorstRelativeError(estimated.estimated_intensities, given), 0.10);
}

}  // namespace
}  // namespace textile::photometric
