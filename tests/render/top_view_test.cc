// The exact top view (docs/render.md, "Accuracy"): in the top view of the plane with --linear and
// one directional light of colour 1, `bump` is albedo * max(0, n . l) per pixel from the maps, and
// `relief-shadow` that times the heightfield's visibility of the light, computed here
// independently of the renderer (8-bit output: 1 level of tolerance).
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <opencv2/core.hpp>
#include <gtest/gtest.h>

#include "render/egl_context.h"
#include "render/renderer.h"
#include "tests/testing/render_maps.h"

namespace textile::render {
namespace {

constexpr int kSize = 96;

class TopView : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    context_ = new EglContext();
    renderer_ = new Renderer();
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete context_;
  }
  static Scene TopScene(ShadingMode mode, glm::dvec3 light) {
    Scene scene;
    scene.geometry = Geometry::kPlane;
    scene.camera.top = true;
    scene.mode = mode;
    scene.linear = true;
    scene.samples = 1;
    scene.width = scene.height = kSize;
    scene.lights = {{false, light, {1, 1, 1}}};
    return scene;
  }
  static EglContext* context_;
  static Renderer* renderer_;
};
EglContext* TopView::context_ = nullptr;
Renderer* TopView::renderer_ = nullptr;

glm::dvec3 Albedo(const SampleMaps& maps, int r, int c) {
  const cv::Vec4b v = maps.albedo.at<cv::Vec4b>(r, c);
  return glm::dvec3(v[0], v[1], v[2]) / 255.0;
}

glm::dvec3 Normal(const SampleMaps& maps, int r, int c) {
  const cv::Vec4b v = maps.normalmap.at<cv::Vec4b>(r, c);
  return glm::normalize(glm::dvec3(v[0], v[1], v[2]) / 127.5 - 1.0);
}

// Height in pixels, bilinear between texel centres, wrapping; (x, y) in pixels, x right, y up,
// texel (r, c) centred at (c + 0.5, -(r + 0.5)).
double Height(const SampleMaps& maps, double x, double y) {
  const int w = maps.normalmap.cols, h = maps.normalmap.rows;
  const double col = x - 0.5, row = -y - 0.5;
  const double c0 = std::floor(col), r0 = std::floor(row);
  const double fc = col - c0, fr = row - r0;
  auto at = [&](double r, double c) {
    const int ri = ((static_cast<int>(r) % h) + h) % h, ci = ((static_cast<int>(c) % w) + w) % w;
    return maps.height_offset + maps.height_scale * maps.normalmap.at<cv::Vec4b>(ri, ci)[3] / 255.0;
  };
  return (1 - fr) * ((1 - fc) * at(r0, c0) + fc * at(r0, c0 + 1)) +
         fr * ((1 - fc) * at(r0 + 1, c0) + fc * at(r0 + 1, c0 + 1));
}

// The smallest clearance (pixels) of the ray from texel (r, c)'s surface point towards the light
// over the heightfield, from half a pixel out (closer, the clearance of any lit point tends to
// 0) up to where the ray rises above the highest point: > 0 means lit.
double Clearance(const SampleMaps& maps, int r, int c, const glm::dvec3& l) {
  const double x0 = c + 0.5, y0 = -(r + 0.5), z0 = Height(maps, x0, y0);
  const double top = maps.height_offset + maps.height_scale;
  const double horizontal = std::hypot(l.x, l.y);
  const double length = (top - z0) / l.z * std::max(horizontal, 1e-9);  // pixels sideways to the top
  double clearance = 1e300;
  for (double s = 0.5; s <= length + 0.02; s += 0.02) {
    const double t = s / std::max(horizontal, 1e-9);
    const double cl = z0 + t * l.z - Height(maps, x0 + t * l.x, y0 + t * l.y);
    clearance = std::min(clearance, cl);
  }
  return clearance;
}

TEST_F(TopView, TextureIsTheAlbedoTexelForTexel) {
  const SampleMaps maps = testing::MapsOf(testing::ProceduralSurface(3, kSize, 3, "s"));
  const RenderOutput out = renderer_->Render(TopScene(ShadingMode::kTexture, {0, 0, 1}), maps);
  ASSERT_EQ(out.rgba.size(), maps.albedo.size());
  EXPECT_EQ(out.triangles, 2);
  int worst = 0;
  for (int r = 0; r < kSize; ++r)
    for (int c = 0; c < kSize; ++c)
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, std::abs(out.rgba.at<cv::Vec4b>(r, c)[k] - maps.albedo.at<cv::Vec4b>(r, c)[k]));
  EXPECT_EQ(worst, 0);
}

TEST_F(TopView, BumpIsAlbedoTimesNDotL) {
  const SampleMaps maps = testing::MapsOf(testing::ProceduralSurface(5, kSize, 3, "s"));
  const glm::dvec3 light(0.5, -0.35, 0.8);
  const RenderOutput out = renderer_->Render(TopScene(ShadingMode::kBump, light), maps);
  const glm::dvec3 l = glm::normalize(light);
  int worst = 0;
  double lo = 1, hi = 0;
  for (int r = 0; r < kSize; ++r) {
    for (int c = 0; c < kSize; ++c) {
      const double shade = std::max(0.0, glm::dot(Normal(maps, r, c), l));
      lo = std::min(lo, shade);
      hi = std::max(hi, shade);
      const glm::dvec3 expected = Albedo(maps, r, c) * shade;
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, std::abs(out.rgba.at<cv::Vec4b>(r, c)[k] -
                                         static_cast<int>(std::lround(expected[k] * 255))));
    }
  }
  EXPECT_LE(worst, 1);
  EXPECT_GT(hi - lo, 0.5) << "the normals must vary for the check to mean something";
}

TEST_F(TopView, ReliefShadowIsBumpTimesHeightfieldVisibility) {
  const SampleMaps maps = testing::MapsOf(testing::ProceduralSurface(7, kSize, 4, "s"));
  const glm::dvec3 light(-0.6, 0.45, 0.45);
  const RenderOutput out = renderer_->Render(TopScene(ShadingMode::kReliefShadow, light), maps);
  const glm::dvec3 l = glm::normalize(light);
  // Where the ray grazes the heightfield within two alpha steps, 8-bit heights cannot decide.
  const double undecided = 2 * maps.height_scale / 255;
  int shadowed = 0, lit = 0, ambiguous = 0, wrong = 0;
  double worst_clearance = 0;
  for (int r = 0; r < kSize; ++r) {
    for (int c = 0; c < kSize; ++c) {
      const double shade = std::max(0.0, glm::dot(Normal(maps, r, c), l));
      const double clearance = Clearance(maps, r, c, l);
      if (shade > 0 && std::abs(clearance) < undecided) {
        ++ambiguous;
        continue;
      }
      const double visibility = clearance > 0 ? 1 : 0;
      (visibility > 0 ? lit : shadowed)++;
      const glm::dvec3 expected = Albedo(maps, r, c) * shade * visibility;
      int error = 0;
      for (int k = 0; k < 3; ++k)
        error = std::max(error, std::abs(out.rgba.at<cv::Vec4b>(r, c)[k] -
                                         static_cast<int>(std::lround(expected[k] * 255))));
      if (error > 1) {
        ++wrong;
        worst_clearance = std::max(worst_clearance, std::abs(clearance));
      }
    }
  }
  const int total = kSize * kSize;
  // A ray march samples the light ray (4 times per texel by default): a ridge thinner than that,
  // grazed by the ray, can be missed. Such pixels are rare and their clearance small.
  EXPECT_LE(wrong, (lit + shadowed) / 1000) << "of " << lit << " lit and " << shadowed << " shadowed pixels";
  EXPECT_LT(worst_clearance, 0.25) << "a pixel decided by more than a grazing ray is wrong";
  std::printf("decided %d (lit %d, shadowed %d), within +-%.3f px of grazing %d, wrong %d (clearance <= %.3f px)\n",
              lit + shadowed, lit, shadowed, undecided, ambiguous, wrong, worst_clearance);
  EXPECT_GT(shadowed, total / 10) << "the light must cast real shadows for the check to mean something";
  EXPECT_GT(lit, total / 3);
  EXPECT_LT(ambiguous, total / 12) << "too few pixels decided";
}

// Largest difference over the RGB channels between the image and expected(r, c) in [0, 1].
template <typename Expected>
int WorstError(const cv::Mat& image, Expected expected) {
  int worst = 0;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const glm::dvec3 e = glm::clamp(expected(r, c), 0.0, 1.0);
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, std::abs(image.at<cv::Vec4b>(r, c)[k] - static_cast<int>(std::lround(e[k] * 255))));
    }
  }
  return worst;
}

TEST_F(TopView, RotationTurnsTheSampleAndItsNormals) {
  const SampleMaps maps = testing::MapsOf(testing::ProceduralSurface(11, kSize, 3, "s"));
  // The sample turned 90 degrees counter-clockwise: maps rotated as images, normals in value.
  SampleMaps turned = maps;  // (rotate into new buffers: a Mat copy shares its pixels)
  turned.albedo = cv::Mat();
  turned.normalmap = cv::Mat();
  cv::rotate(maps.albedo, turned.albedo, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::rotate(maps.normalmap, turned.normalmap, cv::ROTATE_90_COUNTERCLOCKWISE);
  const glm::dvec3 l = glm::normalize(glm::dvec3(0.3, 0.5, 0.8));
  Scene scene = TopScene(ShadingMode::kBump, l);
  scene.rotation_deg = 90;
  Scene flat = scene;
  flat.mode = ShadingMode::kTexture;
  EXPECT_EQ(WorstError(renderer_->Render(flat, maps).rgba, [&](int r, int c) { return Albedo(turned, r, c); }), 0);
  const RenderOutput out = renderer_->Render(scene, maps);
  EXPECT_LE(WorstError(out.rgba, [&](int r, int c) {
              const glm::dvec3 n = Normal(turned, r, c);
              const glm::dvec3 rotated(-n.y, n.x, n.z);
              return Albedo(turned, r, c) * std::max(0.0, glm::dot(rotated, l));
            }),
            1);
}

TEST_F(TopView, LightsAddUp) {
  const SampleMaps maps = testing::MapsOf(testing::ProceduralSurface(13, kSize, 2, "s"));
  Scene scene = TopScene(ShadingMode::kBump, {0.6, 0.1, 0.7});
  scene.lights.push_back({false, {-0.4, -0.5, 0.6}, {0.3, 0.5, 0.2}});
  const RenderOutput out = renderer_->Render(scene, maps);
  EXPECT_LE(WorstError(out.rgba, [&](int r, int c) {
              const glm::dvec3 n = Normal(maps, r, c);
              glm::dvec3 sum(0);
              for (const SceneLight& light : scene.lights)
                sum += light.color * std::max(0.0, glm::dot(n, glm::normalize(light.vector)));
              return Albedo(maps, r, c) * sum;
            }),
            1);
}

TEST_F(TopView, PointLightFallsOffWithDistance) {
  const SampleMaps maps = testing::MapsOf(testing::ProceduralSurface(17, kSize, 2, "s"));
  const glm::dvec3 position(0.3, -0.2, 1.2);
  Scene scene = TopScene(ShadingMode::kBump, position);
  scene.lights[0].point = true;
  const glm::dvec2 plane = BuildModel(Geometry::kPlane).tile_size;
  const RenderOutput out = renderer_->Render(scene, maps);
  EXPECT_LE(WorstError(out.rgba, [&](int r, int c) {
              const glm::dvec3 x(((c + 0.5) / kSize - 0.5) * plane.x, (0.5 - (r + 0.5) / kSize) * plane.y, 0);
              const glm::dvec3 to = position - x;
              const double attenuation = glm::dot(position, position) / glm::dot(to, to);
              return Albedo(maps, r, c) * std::max(0.0, glm::dot(Normal(maps, r, c), glm::normalize(to))) * attenuation;
            }),
            1);
}

}  // namespace
}  // namespace textile::render
