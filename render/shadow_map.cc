#include "render/shadow_map.h"

#include <cmath>
#include <stdexcept>

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "render/shader_program.h"
#include "render/shaders.h"

namespace textile::render {
namespace {

// Margin around the unit sphere, so silhouettes at its edge still land inside the map.
constexpr double kRadius = 1.05;

glm::dvec3 AnyPerpendicular(const glm::dvec3& d) {
  return std::abs(d.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0);
}

}  // namespace

ShadowMaps::ShadowMaps() { Allocate(1); }

ShadowMaps::~ShadowMaps() {
  glDeleteFramebuffers(1, &framebuffer_);
  glDeleteTextures(1, &texture_);
}

void ShadowMaps::Allocate(int size) {
  if (texture_) glDeleteTextures(1, &texture_);
  if (!framebuffer_) glGenFramebuffers(1, &framebuffer_);
  glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D_ARRAY, texture_);
  glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_DEPTH_COMPONENT24, size, size, kMaxLights, 0,
               GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, nullptr);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  size_ = size;
}

glm::dmat4 ShadowMaps::LightViewProjection(const SceneLight& light) {
  if (!light.point) {
    const glm::dvec3 d = glm::normalize(light.vector);
    const glm::dvec3 eye = d * 3.0;
    return glm::ortho(-kRadius, kRadius, -kRadius, kRadius, 3.0 - kRadius, 3.0 + kRadius) *
           glm::lookAt(eye, glm::dvec3(0), AnyPerpendicular(d));
  }
  const double distance = glm::length(light.vector);
  if (distance <= kRadius) throw std::invalid_argument("point light inside the scene's bounding sphere");
  const double fov = 2 * std::asin(kRadius / distance);
  return glm::perspective(fov, 1.0, distance - kRadius, distance + kRadius) *
         glm::lookAt(light.vector, glm::dvec3(0), AnyPerpendicular(light.vector / distance));
}

void ShadowMaps::Render(const std::vector<SceneLight>& lights, int size, ShaderProgram& program,
                        const std::function<void()>& draw) {
  if (size != size_) Allocate(size);
  // NDC [-1, 1] -> texture [0, 1].
  const glm::dmat4 bias = glm::translate(glm::dmat4(1), glm::dvec3(0.5)) *
                          glm::scale(glm::dmat4(1), glm::dvec3(0.5));
  matrices_.clear();
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  glViewport(0, 0, size, size);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  // Slope-scaled depth offset against self-shadowing ("acne") on lit surfaces.
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(2.0f, 4.0f);
  program.Use();
  for (size_t i = 0; i < lights.size() && i < static_cast<size_t>(kMaxLights); ++i) {
    glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, texture_, 0, static_cast<int>(i));
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("shadow map framebuffer incomplete");
    glClear(GL_DEPTH_BUFFER_BIT);
    const glm::dmat4 view_projection = LightViewProjection(lights[i]);
    const glm::mat4 m(view_projection);
    glUniformMatrix4fv(program.Uniform("u_view_projection"), 1, GL_FALSE, glm::value_ptr(m));
    draw();
    matrices_.push_back(glm::mat4(bias * view_projection));
  }
  glDisable(GL_POLYGON_OFFSET_FILL);
}

}  // namespace textile::render
