#include "indexer/synth/calibration_renderer.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/testing/temp_dir.h"

namespace textile::synth {
namespace {

SphereScene Scene() {
  SphereScene scene;
  scene.width = 160, scene.height = 140;
  scene.cx = 77.5, scene.cy = 72.25, scene.radius = 60;
  return scene;
}

TEST(CalibrationRenderer, TheMirrorShowsTheLightWhereItReflectsIt) {
  const SphereScene scene = Scene();
  const Light light = LightFromTiltSlant(30, 40);
  const cv::Mat image = RenderChromeSphere({light}, scene)[0];
  // The half vector between the light and the view is the normal under the highlight.
  const cv::Vec3d n = cv::normalize(light.direction + cv::Vec3d(0, 0, 1));
  const int x = cvRound(scene.cx + n[0] * scene.radius), y = cvRound(scene.cy - n[1] * scene.radius);
  EXPECT_FLOAT_EQ(image.at<cv::Vec3f>(y, x)[1], 1.0f);  // saturated
  EXPECT_NEAR(image.at<cv::Vec3f>(cvRound(scene.cy), cvRound(scene.cx - 30))[1], scene.environment,
              1e-6);
  EXPECT_EQ(image.at<cv::Vec3f>(2, 2)[1], 0.0f);  // background
}

TEST(CalibrationRenderer, TheMatteSphereIsLambertian) {
  const SphereScene scene = Scene();
  Light light = LightFromTiltSlant(200, 30);
  light.intensity = {0.9, 1.1, 1.2};
  const cv::Mat image = RenderMatteSphere({light}, scene)[0];
  const int x = 90, y = 60;
  const double nx = (x - scene.cx) / scene.radius, ny = -(y - scene.cy) / scene.radius;
  const cv::Vec3d n(nx, ny, std::sqrt(1 - nx * nx - ny * ny));
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(image.at<cv::Vec3f>(y, x)[c],
                scene.matte_albedo * light.intensity[c] * n.dot(light.direction), 1e-5);
}

TEST(CalibrationRenderer, WritesBothCapturesAndTheTruth) {
  const testing::TempDir temp("calibration_renderer");
  WriteCalibrationCaptures(temp.path(), RingLights(3, 30), Scene());
  for (const char* file : {"chrome/filenames.txt", "chrome/001.png", "chrome/003.png",
                           "chrome/mask.png", "matte/003.png", "matte/mask.png",
                           "light_directions.txt", "light_intensities.txt", "scene.json"})
    EXPECT_TRUE(std::filesystem::exists(temp / file)) << file;
  std::ifstream in(temp / "light_directions.txt");
  int lines = 0;
  for (std::string line; std::getline(in, line);) lines += !line.empty();
  EXPECT_EQ(lines, 3);
}

}  // namespace
}  // namespace textile::synth
