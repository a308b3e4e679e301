#include "indexer/photometric/photometric_stereo.h"

#include <gtest/gtest.h>

#include "indexer/core/sample_error.h"
#include "indexer/photometric/normal_error.h"
#include "indexer/photometric/reconstruct_error.h"
#include "tests/testing/synthetic_capture.h"

namespace textile::photometric {
namespace {

using textile::testing::Capture;
using textile::testing::CaptureOptions;
using textile::testing::Heightfield;
using textile::testing::RingOfLights;

double ErrorDeg(const PhotometricSample& sample, const Heightfield& field, PsMethod method) {
  PsOptions options;
  options.method = method;
  const PsResult r = SolvePhotometricStereo(sample, options);
  return MeanAngularErrorDeg(r.normal, field.NormalMap(), sample.mask);
}

ReconstructFailure FailureOf(const PhotometricSample& sample, const PsOptions& options = {}) {
  try {
    SolvePhotometricStereo(sample, options);
  } catch (const ReconstructError& e) {
    return e.failure();
  }
  ADD_FAILURE() << "sample '" << sample.id << "' was solved";
  return ReconstructFailure::kUnreadable;
}

TEST(PhotometricStereo, NoiseFreeThreeLightsIsExact) {
  Heightfield field;
  const auto sample = Capture(field, RingOfLights(3, 30), {});
  PsOptions options;
  const PsResult r = SolvePhotometricStereo(sample, options);
  EXPECT_LT(MeanAngularErrorDeg(r.normal, field.NormalMap(), sample.mask), 0.01);
  // Albedo per channel is recovered exactly too.
  const cv::Scalar mean_albedo = cv::mean(r.albedo);
  EXPECT_NEAR(mean_albedo[0], 0.6, 1e-4);
  EXPECT_NEAR(mean_albedo[2], 0.4, 1e-4);
  EXPECT_LT(r.rms_residual, 1e-5);
}

TEST(PhotometricStereo, AlbedoUsesLightIntensities) {
  Heightfield field;
  auto sample = Capture(field, RingOfLights(4, 40), {});
  // Doubling a light's recorded intensity while the image stays the same halves its radiance.
  for (auto& image : sample.images) image *= 2.0;
  sample.light_intensities.assign(4, cv::Vec3d(2, 2, 2));
  const PsResult r = SolvePhotometricStereo(sample, {});
  EXPECT_NEAR(cv::mean(r.albedo)[1], 0.5, 1e-4);
}

TEST(PhotometricStereo, ErrorGrowsLinearlyWithNoise) {
  Heightfield field;
  const auto lights = RingOfLights(6, 40);
  std::vector<double> errors;
  for (double sigma : {0.0025, 0.005, 0.01, 0.02}) {
    CaptureOptions options;
    options.noise_sigma = sigma;
    errors.push_back(ErrorDeg(Capture(field, lights, options), field, PsMethod::kLeastSquares));
  }
  for (size_t i = 1; i < errors.size(); ++i) {
    // Small-noise theory: the angular error is proportional to sigma (doubling each step).
    EXPECT_GT(errors[i] / errors[i - 1], 1.6) << i;
    EXPECT_LT(errors[i] / errors[i - 1], 2.4) << i;
  }
}

TEST(PhotometricStereo, MoreLightsReduceNoiseError) {
  Heightfield field;
  CaptureOptions options;
  options.noise_sigma = 0.01;
  std::vector<double> errors;
  for (int n = 3; n <= 12; ++n)
    errors.push_back(ErrorDeg(Capture(field, RingOfLights(n, 45), options), field,
                              PsMethod::kLeastSquares));
  // Error ~ 1/sqrt(N): twelve lights halve the error of three (within noise of the estimate).
  EXPECT_NEAR(errors.back() / errors.front(), std::sqrt(3.0 / 12.0), 0.15);
  for (size_t i = 3; i < errors.size(); ++i) EXPECT_LT(errors[i], errors[i - 3]) << i + 3;
}

TEST(PhotometricStereo, SmallSlantAmplifiesNoiseAsConditionGrows) {
  Heightfield field;
  field.waves = {{0.75, 2, 1, 0.3}, {0.5, -1, 3, 1.1}};  // gentle: no shadows at any slant
  CaptureOptions options;
  options.noise_sigma = 0.005;
  double previous_error = 0, previous_condition = 0;
  for (double slant : {60.0, 30.0, 15.0, 5.0}) {
    const auto lights = RingOfLights(4, slant);
    const double condition = LightConditionNumber(lights);
    const double error = ErrorDeg(Capture(field, lights, options), field, PsMethod::kLeastSquares);
    EXPECT_GT(condition, previous_condition) << slant;
    EXPECT_GT(error, previous_error) << slant;
    previous_error = error;
    previous_condition = condition;
  }
}

TEST(PhotometricStereo, RefusesNearCoplanarLights) {
  Heightfield field;
  // All lights within half a degree of the view axis: L is nearly rank 1.
  const auto sample = Capture(field, RingOfLights(5, 0.05), {});
  try {
    SolvePhotometricStereo(sample, {});
    FAIL() << "expected a refusal";
  } catch (const ReconstructError& e) {
    EXPECT_EQ(e.failure(), ReconstructFailure::kIllConditioned);
    EXPECT_NE(std::string(e.what()).find("condition number"), std::string::npos) << e.what();
    EXPECT_EQ(e.sample(), "synthetic");
  }
}

TEST(PhotometricStereo, DefaultRefusesWhereNoiseWouldDominate) {
  Heightfield field;
  // Slant 1 deg: condition ~81, where 0.5 % noise already costs ~18 deg; slant 5 deg (~16) passes.
  EXPECT_THROW(SolvePhotometricStereo(Capture(field, RingOfLights(4, 1.0), {}), {}), SampleError);
  EXPECT_NO_THROW(SolvePhotometricStereo(Capture(field, RingOfLights(4, 5.0), {}), {}));
}

TEST(PhotometricStereo, RefusesLightsInOnePlane) {
  Heightfield field;
  // Three distinct directions in the plane y = 0: exactly coplanar through the origin.
  std::vector<cv::Vec3d> lights = {{0.5, 0, 0.866}, {-0.5, 0, 0.866}, {0, 0, 1}};
  const auto sample = Capture(field, lights, {});
  EXPECT_EQ(FailureOf(sample), ReconstructFailure::kIllConditioned);
}

TEST(PhotometricStereo, RefusesFewerThanThreeLights) {
  Heightfield field;
  EXPECT_EQ(FailureOf(Capture(field, RingOfLights(2, 30), {})), ReconstructFailure::kBadInput);
}

TEST(PhotometricStereo, RefusesAnAlbedoOnlySample) {
  Heightfield field;
  auto sample = Capture(field, RingOfLights(4, 30), {});
  sample.albedo_only = true;
  EXPECT_EQ(FailureOf(sample), ReconstructFailure::kBadInput);
}

TEST(PhotometricStereo, RefusesASampleWhereNoPixelSolves) {
  Heightfield field;
  auto sample = Capture(field, RingOfLights(6, 30), {});
  for (cv::Mat& image : sample.images) image.setTo(0);  // all black: every observation shadowed
  EXPECT_EQ(FailureOf(sample), ReconstructFailure::kNoSolvablePixel);
  PsOptions robust;
  robust.method = PsMethod::kRobust;
  EXPECT_EQ(FailureOf(sample, robust), ReconstructFailure::kNoSolvablePixel);
}

TEST(PhotometricStereo, ShadowsBiasLeastSquaresAndRobustRejectsThem) {
  Heightfield field;
  field.waves = {{4.0, 2, 1, 0.3}, {2.7, -1, 3, 1.1}};  // slopes to 50 deg: attached and cast shadows
  CaptureOptions options;
  options.cast_shadows = true;
  const auto sample = Capture(field, RingOfLights(12, 60), options);
  const double ls = ErrorDeg(sample, field, PsMethod::kLeastSquares);
  const double robust = ErrorDeg(sample, field, PsMethod::kRobust);
  EXPECT_GT(ls, 2.0);
  EXPECT_LT(robust, 0.5 * ls);
  EXPECT_LT(robust, 3.5);
}

TEST(PhotometricStereo, RobustRejectsSpecularHighlights) {
  Heightfield field;
  CaptureOptions options;
  options.specular = 0.8;
  const auto sample = Capture(field, RingOfLights(12, 35), options);
  const double ls = ErrorDeg(sample, field, PsMethod::kLeastSquares);
  const double robust = ErrorDeg(sample, field, PsMethod::kRobust);
  EXPECT_LT(robust, 0.5 * ls);
}

TEST(PhotometricStereo, RobustIgnoresSaturatedObservations) {
  Heightfield field;
  CaptureOptions options;
  options.albedo = {1.3, 1.2, 1.1};  // over-exposed: frontal lights clip at full scale
  auto sample = Capture(field, RingOfLights(12, 50), options);
  for (cv::Mat& image : sample.images) image = cv::min(image, 1.0);
  const double ls = ErrorDeg(sample, field, PsMethod::kLeastSquares);
  const double robust = ErrorDeg(sample, field, PsMethod::kRobust);
  EXPECT_GT(ls, 1.0);
  EXPECT_LT(robust, 0.25 * ls);
}

TEST(PhotometricStereo, RobustDropsImagesWithAWrongIntensity) {
  Heightfield field;
  CaptureOptions options;
  options.noise_sigma = 0.002;
  auto sample = Capture(field, RingOfLights(16, 45), options);
  for (int i : {2, 9, 13}) sample.images[i] *= 0.6;  // miscalibrated: 40 % darker than recorded
  PsOptions robust;
  robust.method = PsMethod::kRobust;
  const PsResult r = SolvePhotometricStereo(sample, robust);
  EXPECT_EQ(r.dropped_images, (std::vector<int>{2, 9, 13}));
  EXPECT_LT(MeanAngularErrorDeg(r.normal, field.NormalMap(), sample.mask), 0.5);
  EXPECT_GT(ErrorDeg(sample, field, PsMethod::kLeastSquares), 1.0);
}

TEST(PhotometricStereo, RobustKeepsEveryConsistentImage) {
  Heightfield field;
  CaptureOptions options;
  options.noise_sigma = 0.01;
  PsOptions robust;
  robust.method = PsMethod::kRobust;
  EXPECT_TRUE(SolvePhotometricStereo(Capture(field, RingOfLights(16, 45), options), robust)
                  .dropped_images.empty());
}

TEST(PhotometricStereo, RobustFallsBackToExactFitWithThreeLights) {
  Heightfield field;
  const auto sample = Capture(field, RingOfLights(3, 30), {});
  EXPECT_LT(ErrorDeg(sample, field, PsMethod::kRobust), 0.01);
}

TEST(PhotometricStereo, ParsesMethodNames) {
  EXPECT_EQ(ParsePsMethod("ls"), PsMethod::kLeastSquares);
  EXPECT_EQ(ParsePsMethod("robust"), PsMethod::kRobust);
  EXPECT_THROW(ParsePsMethod("l1"), std::invalid_argument);
}

}  // namespace
}  // namespace textile::photometric
