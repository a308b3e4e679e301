#include "indexer/calibration/sphere.h"

#include <gtest/gtest.h>

#include "indexer/calibration/calibration_capture.h"
#include "indexer/synth/calibration_renderer.h"

namespace textile::calibration {
namespace {

synth::SphereScene OffCentre() {
  synth::SphereScene scene;
  scene.width = 200, scene.height = 160;
  scene.cx = 91.3, scene.cy = 84.7, scene.radius = 61.2;
  return scene;
}

TEST(SphereCircle, FromAMaskToASubPixelCentreAndRadius) {
  const synth::SphereScene scene = OffCentre();
  const Circle c = FitSphereCircle(synth::SphereMask(scene), "test");
  // The pixelated outline moves the centroid by a few hundredths of a pixel.
  EXPECT_NEAR(c.cx, scene.cx, 0.1);
  EXPECT_NEAR(c.cy, scene.cy, 0.1);
  EXPECT_NEAR(c.radius, scene.radius, 0.1);
  EXPECT_LT(c.residual_px, 0.5);
}

TEST(SphereCircle, FoundInMirrorAndMatteImagesWithoutAMask) {
  synth::SphereScene scene = OffCentre();
  scene.noise_sigma = 0.005;
  const std::vector<synth::Light> lights = synth::RingLights(8, 35);
  for (const auto& [surface, images] :
       {std::pair{SphereSurface::kMirror, synth::RenderChromeSphere(lights, scene)},
        std::pair{SphereSurface::kMatte, synth::RenderMatteSphere(lights, scene)}}) {
    const Circle c = FitSphereCircle(FindSphereMask(images, surface), "test");
    EXPECT_NEAR(c.cx, scene.cx, 0.3);
    EXPECT_NEAR(c.cy, scene.cy, 0.3);
    EXPECT_NEAR(c.radius, scene.radius, 0.6);
  }
}

TEST(SphereCircle, RefusesASphereCutByTheFrame) {
  synth::SphereScene scene = OffCentre();
  scene.cx = 40;  // reaches past the left border
  try {
    FitSphereCircle(synth::SphereMask(scene), "chrome capture x");
    FAIL() << "a cut sphere was accepted";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("chrome capture x: the sphere is cut by the frame"),
              std::string::npos) << e.what();
  }
}

TEST(SphereCircle, RefusesAnEmptyOrNonCircularMask) {
  EXPECT_THROW(FitSphereCircle(cv::Mat::zeros(50, 50, CV_8UC1), "m"), CalibrationError);
  cv::Mat square = cv::Mat::zeros(100, 100, CV_8UC1);
  square(cv::Rect(20, 20, 60, 60)) = 255;
  EXPECT_THROW(FitSphereCircle(square, "m"), CalibrationError);
}

TEST(SphereCircle, NormalsInTheDiLiGenTFrame) {
  const Circle c{100, 100, 50, 0};
  EXPECT_LT(cv::norm(SphereNormal(c, 100, 100) - cv::Vec3d(0, 0, 1)), 1e-12);
  EXPECT_LT(cv::norm(SphereNormal(c, 150, 100) - cv::Vec3d(1, 0, 0)), 1e-12);
  // Image rows grow downwards, y up: a point above the centre has n_y > 0.
  EXPECT_GT(SphereNormal(c, 100, 80)[1], 0);
}

}  // namespace
}  // namespace textile::calibration
