#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "indexer/core/enum_names.h"
#include "render/camera.h"
#include "render/geometry.h"

namespace textile::render {

// The thesis's five modes in rising realism (docs/design.md, "Rendering").
enum class ShadingMode { kTexture, kDiffuse, kBump, kRelief, kReliefShadow };
inline constexpr auto kShadingModeNames = MakeEnumNames<ShadingMode>(
    "mode", {{ShadingMode::kTexture, "texture"}, {ShadingMode::kDiffuse, "diffuse"}, {ShadingMode::kBump, "bump"},
             {ShadingMode::kRelief, "relief"}, {ShadingMode::kReliefShadow, "relief-shadow"}});

struct SceneLight {
  bool point = false;
  glm::dvec3 vector{0, 0, 1};  // direction towards the light, or its position
  glm::dvec3 color{1, 1, 1};
};

// How relief mapping marches (Policarpo & Oliveira 2005). The linear search takes
// steps_per_texel samples per texel of the ray's footprint on the texture between the top and the
// bottom of the relief (so the count follows the view angle: one step straight down, many at
// grazing angles), at least min_steps and at most max_steps, then binary_steps bisections. The
// self-shadow ray towards each light is sampled the same way. With relief_scale s > 1 the density
// is s times higher (slopes and ridges are s times sharper). Defaults chosen from the step-count
// sweep (docs/render.md, "Accuracy").
struct ReliefSteps {
  double steps_per_texel = 4.0;
  int min_steps = 4;
  int max_steps = 48;
  int binary_steps = 6;
};

// Everything one panel's image depends on besides the maps.
struct Scene {
  Geometry geometry = Geometry::kTeapot;
  CameraSpec camera;
  std::vector<SceneLight> lights;
  ShadingMode mode = ShadingMode::kReliefShadow;
  bool specular = false;
  double shininess = 32;
  double specular_strength = 0.35;  // k_s = gloss (albedo alpha) * this
  double ambient = 0;               // k_a = albedo * this
  double tiling = 1;
  double relief_scale = 1;
  double rotation_deg = 0;  // the sample turned counter-clockwise on its surface
  ReliefSteps steps;
  glm::dvec4 background{0.5, 0.5, 0.5, 1.0};  // in output (display or linear) values
  bool linear = false;                        // no sRGB encoding
  int width = 512;
  int height = 512;
  int samples = 4;         // multisampling of the shaded pass (1 in the exact top view)
  int shadow_map_size = 1024;
  double tessellation_tolerance_px = 1.0;
};

// A canonical text of every field (the render cache's key, with the maps' identity).
std::string SceneKey(const Scene& scene);

}  // namespace textile::render
