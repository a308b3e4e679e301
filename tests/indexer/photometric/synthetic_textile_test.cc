// Reconstruction of synthetic woven textiles (textile-synth) against their ground truth.
#include <cmath>

#include <gtest/gtest.h>

#include "indexer/photometric/normal_error.h"
#include "indexer/photometric/reconstruct.h"
#include "indexer/synth/capture_renderer.h"
#include "indexer/synth/heightfield.h"
#include "indexer/synth/lights.h"
#include "indexer/synth/textile_spec.h"

namespace textile::photometric {
namespace {

PhotometricSample ToSample(const synth::GroundTruth& truth, const std::vector<synth::Light>& lights,
                           const synth::RenderOptions& render) {
  PhotometricSample s;
  s.id = "synthetic";
  s.images = synth::RenderCaptures(truth, lights, render);
  for (const synth::Light& l : lights) {
    s.light_directions.push_back(l.direction);
    s.light_intensities.push_back(l.intensity);
    s.filenames.push_back("x.png");
  }
  s.mask = cv::Mat(truth.height.size(), CV_8UC1, cv::Scalar(255));
  return s;
}

double HeightRmse(const cv::Mat& h, const cv::Mat& truth) {
  cv::Mat d = h - truth;
  d -= cv::mean(d)[0];
  return std::sqrt(cv::mean(d.mul(d))[0]);
}

struct Case {
  synth::Weave weave;
  double rotation;
};

class SyntheticTextile : public ::testing::TestWithParam<Case> {};

TEST_P(SyntheticTextile, NoiseFreeUnshadowedIsUnderHalfADegree) {
  const synth::TextileSpec spec = synth::RandomTextileSpec(GetParam().weave, 7);
  const synth::GroundTruth truth = synth::GenerateSurface(spec, 128, 128, GetParam().rotation);
  synth::RenderOptions render;
  render.cast_shadows = false;
  const PhotometricSample sample = ToSample(truth, synth::RingLights(4, 45), render);
  for (PsMethod method : {PsMethod::kLeastSquares, PsMethod::kRobust}) {
    ReconstructOptions options;
    options.ps.method = method;
    double rmse[2];
    for (Integrator integrator : {Integrator::kFrankotChellappa, Integrator::kDctPoisson}) {
      options.integrator = integrator;
      const Surface surface = Reconstruct(sample, options);
      if (integrator == Integrator::kFrankotChellappa) {
        EXPECT_LT(MeanAngularErrorDeg(surface.normal, truth.normal, sample.mask), 0.5) << ToString(method);
      }
      rmse[integrator == Integrator::kDctPoisson] = HeightRmse(surface.height, truth.height);
    }
    // The floor set by integration itself: the ground-truth gradients, integrated the same way.
    double floor_rmse[2];
    cv::Mat true_p, true_q, true_g;
    NormalsToGradients(truth.normal, sample.mask, &true_p, &true_q, &true_g);
    for (Integrator integrator : {Integrator::kFrankotChellappa, Integrator::kDctPoisson})
      floor_rmse[integrator == Integrator::kDctPoisson] =
          HeightRmse(IntegrateGradients(true_p, true_q, sample.mask, integrator), truth.height);
    cv::Scalar mean, stddev;
    cv::meanStdDev(truth.height, mean, stddev);
    std::printf("%s rot %.0f %s: height RMSE fc %.3f px, dct %.3f px; from true gradients fc %.3f, "
                "dct %.3f; relief std %.2f px\n",
                synth::ToString(GetParam().weave).c_str(), GetParam().rotation,
                ToString(method).c_str(), rmse[0], rmse[1], floor_rmse[0], floor_rmse[1], stddev[0]);
    for (int k = 0; k < 2; ++k) {
      EXPECT_LT(rmse[k], 2.0 * floor_rmse[k] + 0.1) << k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Weaves, SyntheticTextile,
                         ::testing::Values(Case{synth::Weave::kPlain, 0}, Case{synth::Weave::kSatin5, 23},
                                           Case{synth::Weave::kHerringbone, 41},
                                           Case{synth::Weave::kBasket2, 77}));

TEST(SyntheticTextileShadows, RobustBeatsLeastSquaresUnderCastShadows) {
  const synth::TextileSpec spec = synth::RandomTextileSpec(synth::Weave::kTwill22, 3);
  const synth::GroundTruth truth = synth::GenerateSurface(spec, 128, 128, 0);
  synth::RenderOptions render;
  render.cast_shadows = true;
  render.noise_sigma = 0.002;
  const PhotometricSample sample = ToSample(truth, synth::RingLights(8, 65), render);
  ReconstructOptions options;
  const double ls = MeanAngularErrorDeg(Reconstruct(sample, options).normal, truth.normal, sample.mask);
  options.ps.method = PsMethod::kRobust;
  const double robust = MeanAngularErrorDeg(Reconstruct(sample, options).normal, truth.normal, sample.mask);
  std::printf("twill 8 lights slant 65, shadows: ls %.2f deg, robust %.2f deg\n", ls, robust);
  EXPECT_LT(robust, ls);
}

}  // namespace
}  // namespace textile::photometric
