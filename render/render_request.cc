#include "render/render_request.h"

#include <cmath>

#include <glm/geometric.hpp>

#include "render/shaders.h"

namespace textile::render {
namespace {

constexpr double kShadowRadius = 1.05;  // ShadowMaps' margin around the unit sphere

class Checker {
 public:
  explicit Checker(const std::string& id) : prefix_("render request for sample '" + id + "': ") {}
  [[noreturn]] void Fail(const std::string& cause) const { throw InvalidRequest(prefix_ + cause); }
  double Finite(double v, const std::string& what) const {
    if (std::isnan(v)) Fail(what + " is NaN");
    if (!std::isfinite(v)) Fail(what + " is infinite");
    return v;
  }
  double InRange(double v, double lo, double hi, const std::string& what) const {
    Finite(v, what);
    if (v < lo || v > hi)
      Fail(what + " = " + Format(v) + " is outside [" + Format(lo) + ", " + Format(hi) + "]");
    return v;
  }
  static std::string Format(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", v);
    return buffer;
  }

 private:
  std::string prefix_;
};

}  // namespace

Scene SceneFromRequest(const v1::RenderRequest& r, const RequestLimits& limits) {
  const Checker check(r.sample_id());
  if (r.sample_id().empty()) check.Fail("sample_id is empty");
  Scene scene;
  const v1::Camera& camera = r.camera();
  scene.camera.top = camera.top();
  try {
    scene.geometry = r.geometry().empty() ? (camera.top() ? Geometry::kPlane : Geometry::kTeapot)
                                          : kGeometryNames.Parse(r.geometry());
    if (!r.mode().empty()) scene.mode = kShadingModeNames.Parse(r.mode());
  } catch (const std::invalid_argument& e) {
    check.Fail(e.what());
  }
  if (camera.top() && scene.geometry != Geometry::kPlane)
    check.Fail(std::string("the top camera views the plane only, not the ") + std::string(kGeometryNames.Name(scene.geometry)));
  if (camera.has_azimuth_deg()) scene.camera.azimuth_deg = check.Finite(camera.azimuth_deg(), "camera azimuth_deg");
  if (camera.has_elevation_deg())
    scene.camera.elevation_deg = check.InRange(camera.elevation_deg(), -90, 90, "camera elevation_deg");
  if (camera.has_distance()) {
    scene.camera.distance = check.Finite(camera.distance(), "camera distance");
    if (scene.camera.distance <= 1.0)
      check.Fail("camera distance " + Checker::Format(scene.camera.distance) +
                 " must exceed 1 (every geometry fills the unit sphere)");
    if (scene.camera.distance > 1000) check.Fail("camera distance over 1000");
  }
  if (camera.has_fov_deg()) scene.camera.fov_deg = check.InRange(camera.fov_deg(), 1, 150, "camera fov_deg");

  if (r.lights_size() > kMaxLights)
    check.Fail("at most " + std::to_string(kMaxLights) + " lights, got " + std::to_string(r.lights_size()));
  for (int i = 0; i < r.lights_size(); ++i) {
    const v1::Light& l = r.lights(i);
    const std::string what = "light " + std::to_string(i);
    SceneLight light;
    light.point = l.type() == v1::Light::POINT;
    if (l.type() != v1::Light::POINT && l.type() != v1::Light::DIRECTIONAL)
      check.Fail(what + ": unknown type " + std::to_string(l.type()));
    light.vector = {check.Finite(l.x(), what + " x"), check.Finite(l.y(), what + " y"),
                    check.Finite(l.z(), what + " z")};
    const double length = glm::length(light.vector);
    if (length == 0) check.Fail(what + (light.point ? ": point light at the origin" : ": zero direction"));
    if (light.point && scene.mode == ShadingMode::kReliefShadow && length <= kShadowRadius)
      check.Fail(what + ": a point light must lie outside the unit sphere the geometry fills (distance > " +
                 Checker::Format(kShadowRadius) + ") for the scene's shadow map");
    if (l.has_color()) {
      light.color = {check.Finite(l.color().r(), what + " colour r"),
                     check.Finite(l.color().g(), what + " colour g"),
                     check.Finite(l.color().b(), what + " colour b")};
      if (light.color.x < 0 || light.color.y < 0 || light.color.z < 0)
        check.Fail(what + ": negative colour");
      if (light.color == glm::dvec3(0)) check.Fail(what + ": colour is zero (it would add nothing)");
    }
    scene.lights.push_back(light);
  }
  if (scene.lights.empty()) scene.lights.push_back({false, {-1, -1, 2}, {1, 1, 1}});

  if (r.width() < 0 || r.height() < 0)
    check.Fail("negative size " + std::to_string(r.width()) + "x" + std::to_string(r.height()));
  if (r.has_tiling()) {
    scene.tiling = check.Finite(r.tiling(), "tiling");
    if (scene.tiling <= 0 || scene.tiling > limits.max_tiling)
      check.Fail("tiling " + Checker::Format(scene.tiling) + " is outside (0, " +
                 Checker::Format(limits.max_tiling) + "]");
  }
  if (r.has_relief_scale())
    scene.relief_scale = check.InRange(r.relief_scale(), 0, limits.max_relief_scale, "relief_scale");
  if (r.has_shininess()) scene.shininess = check.InRange(r.shininess(), 1, 10000, "shininess");
  if (r.has_ambient()) scene.ambient = check.InRange(r.ambient(), 0, 1, "ambient");
  scene.specular = r.specular();
  scene.linear = r.linear();
  scene.rotation_deg = check.Finite(r.rotation_deg(), "rotation_deg");
  if (r.has_background()) {
    const auto& b = r.background();
    scene.background = {check.InRange(b.r(), 0, 1, "background r"), check.InRange(b.g(), 0, 1, "background g"),
                        check.InRange(b.b(), 0, 1, "background b"), check.InRange(b.a(), 0, 1, "background a")};
  }
  if (r.max_linear_steps() != 0)
    scene.steps.max_steps = static_cast<int>(
        check.InRange(r.max_linear_steps(), 1, limits.max_linear_steps, "max_linear_steps"));
  scene.steps.min_steps = std::min(scene.steps.min_steps, scene.steps.max_steps);
  if (r.binary_steps() != 0)
    scene.steps.binary_steps =
        static_cast<int>(check.InRange(r.binary_steps(), 1, limits.max_binary_steps, "binary_steps"));
  // The size is checked here when it is given, so a bad request fails before any maps are read.
  if (r.width() > limits.max_width || r.height() > limits.max_height)
    check.Fail("size " + std::to_string(r.width()) + "x" + std::to_string(r.height()) +
               " over the limit " + std::to_string(limits.max_width) + "x" +
               std::to_string(limits.max_height));
  scene.width = r.width() > 0 ? r.width() : 512;
  scene.height = r.height() > 0 ? r.height() : 512;
  if (scene.camera.top) scene.samples = 1;  // exact texel-per-pixel images
  return scene;
}

void ResolveSize(const v1::RenderRequest& r, const SampleMaps& maps, const RequestLimits& limits,
                 Scene* scene) {
  if (scene->camera.top) {
    if (r.width() == 0) scene->width = static_cast<int>(std::lround(maps.albedo.cols * scene->tiling));
    if (r.height() == 0) scene->height = static_cast<int>(std::lround(maps.albedo.rows * scene->tiling));
  }
  const Checker check(r.sample_id());
  if (scene->width > limits.max_width || scene->height > limits.max_height)
    check.Fail("size " + std::to_string(scene->width) + "x" + std::to_string(scene->height) +
               " over the limit " + std::to_string(limits.max_width) + "x" +
               std::to_string(limits.max_height));
  if (scene->width < 1 || scene->height < 1) check.Fail("empty image");
}

}  // namespace textile::render
