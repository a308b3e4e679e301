#include "render/render_request.h"

#include <cmath>

#include <gtest/gtest.h>

#include "render/request_text.h"

namespace textile::render {
namespace {

v1::RenderRequest Valid() {
  v1::RenderRequest r;
  r.set_sample_id("s1");
  return r;
}

std::string Refusal(const v1::RenderRequest& r) {
  try {
    SceneFromRequest(r, RequestLimits{});
  } catch (const InvalidRequest& e) {
    return e.what();
  }
  return "";
}

TEST(RenderRequest, DefaultsAreTheDocumentedOnes) {
  const Scene s = SceneFromRequest(Valid(), RequestLimits{});
  EXPECT_EQ(s.geometry, Geometry::kTeapot);
  EXPECT_EQ(s.mode, ShadingMode::kReliefShadow);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].vector, glm::dvec3(-1, -1, 2));
  EXPECT_EQ(s.width, 512);
  EXPECT_EQ(s.camera.distance, 3.2);
  EXPECT_FALSE(s.linear);
  v1::RenderRequest top = Valid();
  top.mutable_camera()->set_top(true);
  EXPECT_EQ(SceneFromRequest(top, RequestLimits{}).geometry, Geometry::kPlane);
  EXPECT_EQ(SceneFromRequest(top, RequestLimits{}).samples, 1);
}

TEST(RenderRequest, BadRequestsNameTheSampleAndTheCause) {
  auto with = [](auto edit) {
    v1::RenderRequest r = Valid();
    edit(&r);
    return Refusal(r);
  };
  EXPECT_EQ(with([](auto* r) { r->set_sample_id(""); }), "render request for sample '': sample_id is empty");
  EXPECT_EQ(with([](auto* r) { r->mutable_camera()->set_azimuth_deg(NAN); }),
            "render request for sample 's1': camera azimuth_deg is NaN");
  EXPECT_EQ(with([](auto* r) { r->mutable_camera()->set_distance(INFINITY); }),
            "render request for sample 's1': camera distance is infinite");
  EXPECT_NE(with([](auto* r) { r->mutable_camera()->set_distance(0.5); }).find("must exceed 1"), std::string::npos);
  EXPECT_NE(with([](auto* r) { r->mutable_camera()->set_fov_deg(179); }).find("fov_deg = 179 is outside"), std::string::npos);
  EXPECT_EQ(with([](auto* r) { r->add_lights(); }), "render request for sample 's1': light 0: zero direction");
  EXPECT_EQ(with([](auto* r) { r->add_lights()->set_type(v1::Light::POINT); }),
            "render request for sample 's1': light 0: point light at the origin");
  EXPECT_NE(with([](auto* r) {
              auto* l = r->add_lights();
              l->set_z(1);
              l->mutable_color();
            }).find("colour is zero"),
            std::string::npos);
  EXPECT_NE(with([](auto* r) {
              auto* l = r->add_lights();
              l->set_z(1);
              l->mutable_color()->set_g(NAN);
            }).find("light 0 colour g is NaN"),
            std::string::npos);
  EXPECT_NE(with([](auto* r) {
              auto* l = r->add_lights();
              l->set_type(v1::Light::POINT);
              l->set_z(0.5);
            }).find("outside the unit sphere"),
            std::string::npos);
  EXPECT_NE(with([](auto* r) {
              for (int i = 0; i < 5; ++i) r->add_lights()->set_z(1);
            }).find("at most 4 lights, got 5"),
            std::string::npos);
  EXPECT_EQ(with([](auto* r) { r->set_height(3000); }),
            "render request for sample 's1': size 0x3000 over the limit 2048x2048");
  EXPECT_NE(with([](auto* r) { r->set_width(-5); }).find("negative size"), std::string::npos);
  EXPECT_NE(with([](auto* r) { r->set_geometry("cube"); }).find("unknown geometry 'cube' (known: plane, sheet"), std::string::npos);
  EXPECT_NE(with([](auto* r) { r->set_mode("x-ray"); }).find("unknown mode 'x-ray' (known: texture, diffuse"), std::string::npos);
  EXPECT_NE(with([](auto* r) { r->set_tiling(0); }).find("tiling 0 is outside"), std::string::npos);
  EXPECT_NE(with([](auto* r) { r->set_rotation_deg(NAN); }).find("rotation_deg is NaN"), std::string::npos);
  EXPECT_NE(with([](auto* r) { r->set_max_linear_steps(100000); }).find("max_linear_steps"), std::string::npos);
  EXPECT_NE(with([](auto* r) {
              r->set_geometry("teapot");
              r->mutable_camera()->set_top(true);
            }).find("the top camera views the plane only"),
            std::string::npos);
  EXPECT_EQ(with([](auto*) {}), "");
}

TEST(RenderRequest, TheTopViewIsOnePixelPerTexel) {
  v1::RenderRequest r = Valid();
  r.mutable_camera()->set_top(true);
  r.set_tiling(2);
  Scene s = SceneFromRequest(r, RequestLimits{});
  SampleMaps maps;
  maps.albedo = maps.normalmap = cv::Mat(100, 120, CV_8UC4);
  ResolveSize(r, maps, RequestLimits{}, &s);
  EXPECT_EQ(s.width, 240);
  EXPECT_EQ(s.height, 200);
  RequestLimits small;
  small.max_width = small.max_height = 128;
  EXPECT_THROW(ResolveSize(r, maps, small, &s), InvalidRequest);
}

TEST(RequestText, CameraLightSizeBackground) {
  v1::Camera camera;
  ParseCamera("orbit:30,-10.5,4", &camera);
  EXPECT_DOUBLE_EQ(camera.azimuth_deg(), 30);
  EXPECT_DOUBLE_EQ(camera.elevation_deg(), -10.5);
  EXPECT_DOUBLE_EQ(camera.distance(), 4);
  ParseCamera("top", &camera);
  EXPECT_TRUE(camera.top());
  EXPECT_FALSE(camera.has_distance());
  const v1::Light dir = ParseLight("dir:1,2,3");
  EXPECT_EQ(dir.type(), v1::Light::DIRECTIONAL);
  EXPECT_FALSE(dir.has_color());
  const v1::Light point = ParseLight("point:0,0,3,1,0.5,0.25");
  EXPECT_EQ(point.type(), v1::Light::POINT);
  EXPECT_FLOAT_EQ(point.color().b(), 0.25f);
  int w = 0, h = 0;
  ParseSize("640x480", &w, &h);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 480);
  EXPECT_FLOAT_EQ(ParseBackground("0,0.5,1").a(), 1.f);
  for (const char* bad : {"orbit:1,2", "orbit:1,2,3x", "side", "orbit:nan,1,3"})
    EXPECT_THROW(ParseCamera(bad, &camera), std::invalid_argument) << bad;
  for (const char* bad : {"dir:1,2", "spot:1,2,3", "dir:1,2,3,4", "dir:1,,3"})
    EXPECT_THROW(ParseLight(bad), std::invalid_argument) << bad;
  for (const char* bad : {"640", "640x", "0x10", "-1x5", "12.5x4"}) EXPECT_THROW(ParseSize(bad, &w, &h), std::invalid_argument) << bad;
}

}  // namespace
}  // namespace textile::render
