#pragma once

#include <functional>
#include <vector>

#include <glm/mat4x4.hpp>

#include "render/scene.h"

namespace textile::render {

class ShaderProgram;

// Shadow mapping (Williams 1978, "Casting curved shadows on curved surfaces"): the scene's depth
// seen from each light, one layer of a depth texture array per light, compared in light space by
// the fragment shader (sampler2DArrayShadow). Every geometry fits the unit sphere, so a
// directional light's map is an orthographic view of that sphere and a point light's a
// perspective one that just contains it (the light must be outside it). Needs a current context.
class ShadowMaps {
 public:
  ShadowMaps();
  ~ShadowMaps();
  ShadowMaps(const ShadowMaps&) = delete;
  ShadowMaps& operator=(const ShadowMaps&) = delete;

  // Fills one layer per light (size x size texels): `draw` issues the geometry's draw calls with
  // `program` bound and its u_view_projection set.
  void Render(const std::vector<SceneLight>& lights, int size, ShaderProgram& program,
              const std::function<void()>& draw);

  unsigned texture() const { return texture_; }
  // World -> [0, 1]^3 of each light's map (the matrix the shader compares in).
  const std::vector<glm::mat4>& matrices() const { return matrices_; }
  int size() const { return size_; }

  static glm::dmat4 LightViewProjection(const SceneLight& light);

 private:
  void Allocate(int size);
  unsigned texture_ = 0;
  unsigned framebuffer_ = 0;
  int size_ = 0;
  std::vector<glm::mat4> matrices_;
};

}  // namespace textile::render
