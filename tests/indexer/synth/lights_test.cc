#include "indexer/synth/lights.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "tests/testing/temp_dir.h"

namespace textile::synth {
namespace {
namespace fs = std::filesystem;

void ExpectInvalid(const std::function<void()>& fn, const std::string& text) {
  try {
    fn();
    FAIL() << "expected std::invalid_argument containing '" << text << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(SynthLights, TiltSlantGivesTheLightDirection) {
  // l = (cos t sin s, sin t sin s, cos s) (docs/design.md).
  const Light l = LightFromTiltSlant(90, 30);
  EXPECT_NEAR(l.direction[0], 0, 1e-12);
  EXPECT_NEAR(l.direction[1], 0.5, 1e-12);
  EXPECT_NEAR(l.direction[2], std::sqrt(3.0) / 2, 1e-12);
  EXPECT_EQ(l.intensity, cv::Vec3d(1, 1, 1));
  const Light m = LightFromTiltSlant(225, 60);
  EXPECT_NEAR(m.direction[0], -std::sqrt(0.5) * std::sin(CV_PI / 3), 1e-12);
  EXPECT_NEAR(cv::norm(m.direction), 1, 1e-12);
}

TEST(SynthLights, RingIsEvenlySpacedAtOneSlant) {
  const std::vector<Light> ring = RingLights(4, 40);
  ASSERT_EQ(ring.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(std::acos(ring[i].direction[2]) * 180 / CV_PI, 40, 1e-9);
    const double tilt = std::atan2(ring[i].direction[1], ring[i].direction[0]) * 180 / CV_PI;
    EXPECT_NEAR(std::remainder(tilt - 90.0 * i, 360.0), 0, 1e-9);
  }
  EXPECT_EQ(RingLights(3, 45).size(), 3u);
}

TEST(SynthLights, ParsesListsAndRejectsBadOnes) {
  const std::vector<Light> ts = ParseTiltSlantList("0,45; 120,45;240, 30");
  ASSERT_EQ(ts.size(), 3u);
  EXPECT_NEAR(ts[2].direction[2], std::cos(CV_PI / 6), 1e-12);
  const std::vector<Light> v = ParseLightVectors("0,0,2;1,0,1");
  ASSERT_EQ(v.size(), 2u);
  EXPECT_NEAR(v[0].direction[2], 1, 1e-12);
  EXPECT_NEAR(v[1].direction[0], std::sqrt(0.5), 1e-12);

  ExpectInvalid([] { LightFromTiltSlant(0, 0); }, "outside (0, 90)");
  ExpectInvalid([] { LightFromTiltSlant(0, 90); }, "outside (0, 90)");
  ExpectInvalid([] { ParseTiltSlantList("0,45;10,95"); }, "outside (0, 90)");
  ExpectInvalid([] { ParseTiltSlantList("0,45;abc,30"); }, "not a number");
  ExpectInvalid([] { ParseTiltSlantList("0,45,3"); }, "expected 2");
  ExpectInvalid([] { ParseLightVectors("0,0,0"); }, "zero");
  ExpectInvalid([] { ParseLightVectors("0,0,-1"); }, "above the surface");
  ExpectInvalid([] { RingLights(0, 45); }, "at least 1");
}

TEST(SynthLights, ReadsDiligentFileWithIntensities) {
  const ::textile::testing::TempDir temp("synth_lights");
  const fs::path dir = temp.path();
  std::ofstream(dir / "light_directions.txt") << "0 0 1\n0.5 0 0.866\n\n0 -0.5 0.866\n";
  std::ofstream(dir / "light_intensities.txt") << "1 1 1\n0.9 1.0 1.1\n1.2 1.2 1.2\n";
  const std::vector<Light> lights = ReadLightFile(dir / "light_directions.txt");
  ASSERT_EQ(lights.size(), 3u);
  EXPECT_NEAR(cv::norm(lights[1].direction), 1, 1e-12);
  EXPECT_NEAR(lights[2].direction[1], -0.5 / std::sqrt(0.25 + 0.866 * 0.866), 1e-12);
  EXPECT_EQ(lights[1].intensity, cv::Vec3d(0.9, 1.0, 1.1));
  std::ofstream(dir / "light_directions.txt") << "0 0 1\n0 0 0\n";
  ExpectInvalid([&] { ReadLightFile(dir / "light_directions.txt"); }, "light 2");
  ExpectInvalid([&] { ReadLightFile(dir / "missing.txt"); }, "cannot open");
}

TEST(SynthLights, RandomIntensitiesStayInRange) {
  std::vector<Light> lights = RingLights(16, 45);
  cv::RNG rng(3);
  RandomiseIntensities(&lights, &rng);
  double lo = 10, hi = 0;
  for (const Light& l : lights)
    for (int c = 0; c < 3; ++c) {
      lo = std::min(lo, l.intensity[c]);
      hi = std::max(hi, l.intensity[c]);
    }
  EXPECT_GE(lo, 0.8);
  EXPECT_LE(hi, 1.2);
  EXPECT_GT(hi - lo, 0.2);  // really random, not all 1
}

}  // namespace
}  // namespace textile::synth
