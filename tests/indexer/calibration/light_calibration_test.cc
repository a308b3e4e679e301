#include "indexer/calibration/light_calibration.h"

#include <cmath>

#include <gtest/gtest.h>

#include "indexer/calibration/calibration_output.h"
#include "indexer/synth/calibration_renderer.h"

namespace textile::calibration {
namespace {

// Two rings of lights with uneven RGB intensities, a noisy, off-centre 320 px capture.
struct Rig {
  std::vector<synth::Light> lights;
  synth::SphereScene scene;
  CalibrationCapture chrome, matte;
};

Rig MakeRig(bool masks) {
  Rig rig;
  rig.lights = synth::RingLights(8, 25);
  for (const synth::Light& l : synth::RingLights(8, 50, 22.5)) rig.lights.push_back(l);
  cv::RNG rng(7);
  synth::RandomiseIntensities(&rig.lights, &rng, 0.7, 1.3);
  rig.scene.width = rig.scene.height = 320;
  rig.scene.cx = 171.6, rig.scene.cy = 148.2, rig.scene.radius = 125;
  rig.scene.noise_sigma = 0.005;
  rig.scene.noise_seed = 3;
  rig.chrome.images = synth::RenderChromeSphere(rig.lights, rig.scene);
  rig.matte.images = synth::RenderMatteSphere(rig.lights, rig.scene);
  for (size_t i = 0; i < rig.lights.size(); ++i)
    rig.chrome.filenames.push_back(std::to_string(i + 1) + ".png");
  rig.matte.filenames = rig.chrome.filenames;
  if (masks) rig.chrome.mask = rig.matte.mask = synth::SphereMask(rig.scene);
  return rig;
}

void ExpectMeetsTheBounds(const Rig& rig, const Calibration& calibration) {
  ASSERT_EQ(calibration.refused(), 0);
  double sum = 0, worst = 0;
  cv::Vec3d mean_truth(0, 0, 0);
  for (const synth::Light& l : rig.lights) mean_truth += l.intensity;
  const double truth_scale = (mean_truth[0] + mean_truth[1] + mean_truth[2]) / (3 * rig.lights.size());
  double worst_intensity = 0;
  for (size_t i = 0; i < rig.lights.size(); ++i) {
    const LightCalibration& l = calibration.lights[i];
    const double angle =
        std::acos(std::min(1.0, l.direction.dot(rig.lights[i].direction))) * 180 / CV_PI;
    sum += angle;
    worst = std::max(worst, angle);
    for (int c = 0; c < 3; ++c)
      worst_intensity = std::max(
          worst_intensity, std::abs(l.intensity[c] / (rig.lights[i].intensity[c] / truth_scale) - 1));
    EXPECT_LT(l.fit_residual, 0.05);
  }
  EXPECT_LT(sum / rig.lights.size(), 0.5);
  EXPECT_LT(worst, 1.0);
  EXPECT_LT(worst_intensity, 0.02);
}

TEST(LightCalibration, DirectionsAndIntensitiesWithMasks) {
  const Rig rig = MakeRig(true);
  ExpectMeetsTheBounds(rig, CalibrateLights(rig.chrome, &rig.matte));
}

TEST(LightCalibration, DirectionsAndIntensitiesWithTheSpheresFoundInTheImages) {
  const Rig rig = MakeRig(false);
  const Calibration calibration = CalibrateLights(rig.chrome, &rig.matte);
  EXPECT_FALSE(calibration.chrome_mask_given);
  ExpectMeetsTheBounds(rig, calibration);
}

TEST(LightCalibration, AFlatCardGivesTheIntensities) {
  Rig rig = MakeRig(true);
  // A white card facing the camera under each light: I = a E l_z everywhere.
  for (size_t i = 0; i < rig.lights.size(); ++i) {
    const cv::Vec3d e = 0.6 * rig.lights[i].direction[2] * rig.lights[i].intensity;
    rig.matte.images[i] = cv::Mat(rig.scene.height, rig.scene.width, CV_32FC3,
                                  cv::Scalar(e[0], e[1], e[2]));
  }
  rig.matte.mask = cv::Mat();
  CalibrationOptions options;
  options.matte_card = true;
  ExpectMeetsTheBounds(rig, CalibrateLights(rig.chrome, &rig.matte, options));
}

TEST(LightCalibration, ABadImageRefusesItsLightOnlyAndTheReportSaysWhy) {
  Rig rig = MakeRig(true);
  rig.chrome.images[3] = cv::max(rig.chrome.images[3], rig.chrome.images[11]);
  const Calibration calibration = CalibrateLights(rig.chrome, &rig.matte);
  EXPECT_EQ(calibration.refused(), 1);
  EXPECT_EQ(calibration.lights[3].refused.rfind("two highlights", 0), 0u);
  const nlohmann::json report = CalibrationJson(calibration);
  EXPECT_EQ(report["refused"], 1);
  EXPECT_EQ(report["lights"][3]["image"], "4.png");
  EXPECT_FALSE(report["lights"][3]["accepted"].get<bool>());
  EXPECT_TRUE(report["lights"][2]["accepted"].get<bool>());
  EXPECT_TRUE(report["lights"][2].contains("fit_residual"));
}

TEST(LightCalibration, RefusesAMatteCaptureOfAnotherLightCount) {
  Rig rig = MakeRig(true);
  rig.matte.images.pop_back();
  EXPECT_THROW(CalibrateLights(rig.chrome, &rig.matte), CalibrationError);
}

}  // namespace
}  // namespace textile::calibration
