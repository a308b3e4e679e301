#pragma once

#include <string>

namespace textile::render {

constexpr int kMaxLights = 4;

// GLSL 3.30 core sources. The scene pass shades one mode of the five (docs/render.md; `mode` 0-4 in
// ShadingMode order; one program per mode and specular switch) with Phong's model, I = k_a +
// sum_lights f_att (k_d (n . l) + k_s (r . e)^k) times each light's visibility (relief self-shadow,
// shadow map); the depth pass fills a shadow map layer.
const std::string& SceneVertexShader();
std::string SceneFragmentShader(int mode, bool specular);
const std::string& DepthVertexShader();
const std::string& DepthFragmentShader();

}  // namespace textile::render
