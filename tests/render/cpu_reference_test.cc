// The GPU path against the CPU reference ray-marcher on the plane (docs/render.md, "Accuracy"):
// PSNR per mode at the default step counts, from an oblique camera that magnifies the map (no mip
// levels involved), with a relief deep enough to shift and shadow the texture visibly.
#include <cmath>

#include <gtest/gtest.h>

#include "render/cpu_reference.h"
#include "render/egl_context.h"
#include "render/renderer.h"
#include "tests/testing/render_maps.h"

namespace textile::render {
namespace {

struct Case {
  ShadingMode mode;
  bool specular;
  double min_psnr;
};

void PrintTo(const Case& c, std::ostream* out) {
  *out << kShadingModeNames.Name(c.mode) << (c.specular ? " + specular" : "") << " >= " << c.min_psnr << " dB";
}

class CpuReference : public ::testing::TestWithParam<Case> {
 protected:
  static void SetUpTestSuite() {
    context_ = new EglContext();
    renderer_ = new Renderer();
    maps_ = new SampleMaps(testing::MapsOf(testing::ProceduralSurface(21, 64, 3, "deep")));
  }
  static void TearDownTestSuite() {
    delete maps_;
    delete renderer_;
    delete context_;
  }
  static Scene Oblique(ShadingMode mode) {
    Scene scene;
    scene.geometry = Geometry::kPlane;
    scene.camera = {false, 20, 50, 2.6, 35};
    scene.mode = mode;
    scene.width = scene.height = 128;
    scene.samples = 1;
    scene.lights = {{false, {-1, -0.5, 0.9}, {1, 1, 1}}, {true, {0.8, 0.9, 1.6}, {0.4, 0.35, 0.3}}};
    return scene;
  }
  static EglContext* context_;
  static Renderer* renderer_;
  static SampleMaps* maps_;
};
EglContext* CpuReference::context_ = nullptr;
Renderer* CpuReference::renderer_ = nullptr;
SampleMaps* CpuReference::maps_ = nullptr;

TEST_P(CpuReference, GpuMatchesTheReference) {
  Scene scene = Oblique(GetParam().mode);
  scene.specular = GetParam().specular;
  const cv::Mat gpu = renderer_->Render(scene, *maps_).rgba;
  const cv::Mat cpu = RenderReference(scene, *maps_);
  const double psnr = Psnr(gpu, cpu);
  std::printf("%s%s: PSNR %.2f dB\n", std::string(kShadingModeNames.Name(scene.mode)).c_str(), scene.specular ? " + specular" : "", psnr);
  EXPECT_GE(psnr, GetParam().min_psnr);
}

INSTANTIATE_TEST_SUITE_P(Modes, CpuReference,
                         ::testing::Values(Case{ShadingMode::kTexture, false, 35}, Case{ShadingMode::kDiffuse, false, 35},
                                           Case{ShadingMode::kBump, false, 35}, Case{ShadingMode::kRelief, false, 35},
                                           Case{ShadingMode::kReliefShadow, false, 35},
                                           Case{ShadingMode::kReliefShadow, true, 35}),
                         [](const auto& info) {
                           std::string name(kShadingModeNames.Name(info.param.mode));
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name + (info.param.specular ? "_specular" : "");
                         });

// The accuracy check means something only if relief mapping changes the image a lot: parallax
// and self-shadowing must move it far from plain bump mapping.
TEST_F(CpuReference, ReliefIsFarFromBump) {
  const cv::Mat relief = RenderReference(Oblique(ShadingMode::kRelief), *maps_);
  const cv::Mat bump = RenderReference(Oblique(ShadingMode::kBump), *maps_);
  EXPECT_LT(Psnr(relief, bump), 30);
}

TEST(Psnr, OfKnownImages) {
  cv::Mat a(8, 8, CV_8UC4, cv::Scalar(100, 100, 100, 255)), b = a.clone();
  EXPECT_TRUE(std::isinf(Psnr(a, b)));
  b.setTo(cv::Scalar(110, 110, 110, 255));  // MSE 100
  EXPECT_NEAR(Psnr(a, b), 10 * std::log10(255.0 * 255.0 / 100), 1e-9);
}

}  // namespace
}  // namespace textile::render
