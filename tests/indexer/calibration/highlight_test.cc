#include "indexer/calibration/highlight.h"

#include <cmath>

#include <gtest/gtest.h>

#include "indexer/synth/calibration_renderer.h"

namespace textile::calibration {
namespace {

synth::SphereScene Scene() {
  synth::SphereScene scene;
  scene.width = scene.height = 240;
  scene.cx = 117.4, scene.cy = 124.8, scene.radius = 100;
  scene.noise_sigma = 0.005;
  return scene;
}

Circle CircleOf(const synth::SphereScene& s) { return {s.cx, s.cy, s.radius, 0}; }

double AngleDeg(const cv::Vec3d& a, const cv::Vec3d& b) {
  return std::acos(std::clamp(cv::normalize(a).dot(cv::normalize(b)), -1.0, 1.0)) * 180 / CV_PI;
}

TEST(Highlight, MirrorReflectionLaw) {
  EXPECT_LT(cv::norm(MirrorLightDirection({0, 0, 1}) - cv::Vec3d(0, 0, 1)), 1e-12);
  const double h = std::sqrt(0.5);
  EXPECT_LT(cv::norm(MirrorLightDirection({h, 0, h}) - cv::Vec3d(1, 0, 0)), 1e-12);
}

TEST(Highlight, CentroidGivesTheLightWithinAThirdOfADegreeOnA100PxSphere) {
  const synth::SphereScene scene = Scene();
  const auto lights = synth::ParseTiltSlantList("0,10;75,30;160,45;250,55;330,20");
  const std::vector<cv::Mat> images = synth::RenderChromeSphere(lights, scene);
  for (size_t i = 0; i < lights.size(); ++i) {
    const Highlight h = FindHighlight(images[i], CircleOf(scene));
    ASSERT_TRUE(h.refused.empty()) << h.refused;
    EXPECT_GT(h.saturated_pixels, 0);
    const cv::Vec3d l = MirrorLightDirection(SphereNormal(CircleOf(scene), h.x, h.y));
    EXPECT_LT(AngleDeg(l, lights[i].direction), 0.33) << "light " << i;
  }
}

TEST(Highlight, RefusesNoHighlight) {
  synth::SphereScene scene = Scene();
  scene.light_radiance = 0;  // the light is off: only the room is reflected
  const auto images = synth::RenderChromeSphere(synth::RingLights(1, 30), scene);
  const Highlight h = FindHighlight(images[0], CircleOf(scene));
  EXPECT_EQ(h.refused.rfind("no highlight", 0), 0u) << h.refused;
}

TEST(Highlight, RefusesTwoHighlights) {
  const synth::SphereScene scene = Scene();
  const auto images = synth::RenderChromeSphere(synth::ParseTiltSlantList("0,30;180,30"), scene);
  const Highlight h = FindHighlight(cv::max(images[0], images[1]), CircleOf(scene));
  EXPECT_EQ(h.refused.rfind("two highlights", 0), 0u) << h.refused;
}

TEST(Highlight, RefusesASaturatedBlobTooLarge) {
  synth::SphereScene scene = Scene();
  scene.light_radius_deg = 15;  // a wide, near light
  const auto images = synth::RenderChromeSphere(synth::RingLights(1, 30), scene);
  const Highlight h = FindHighlight(images[0], CircleOf(scene));
  EXPECT_EQ(h.refused.rfind("saturated blob too large", 0), 0u) << h.refused;
}

}  // namespace
}  // namespace textile::calibration
