#include "render/renderer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "render/camera.h"
#include "render/shader_program.h"
#include "render/shaders.h"
#include "render/shadow_map.h"
#include "render/tessellation.h"

namespace textile::render {
namespace {

constexpr size_t kResidentSamples = 8;
constexpr size_t kResidentMeshes = 16;

double Ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

// RGBA8 maps as GL_RGBA8; a single 16-bit channel (the height) as GL_R16.
GLuint UploadTexture(const cv::Mat& image) {
  GLuint texture = 0;
  glGenTextures(1, &texture);
  glBindTexture(GL_TEXTURE_2D, texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  const cv::Mat dense = image.isContinuous() ? image : image.clone();
  if (dense.type() == CV_16UC1) {
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R16, dense.cols, dense.rows, 0, GL_RED, GL_UNSIGNED_SHORT, dense.data);
  } else {
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, dense.cols, dense.rows, 0, GL_RGBA, GL_UNSIGNED_BYTE, dense.data);
  }
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  return texture;
}

// "name[i]" (snprintf: GCC 12 warns falsely on string concatenation here).
std::string Indexed(const char* name, int i) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%s[%d]", name, i);
  return buffer;
}

void SetVec3(int location, const glm::dvec3& v) {
  glUniform3f(location, static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z));
}

}  // namespace

struct Renderer::GpuSample {
  GLuint albedo = 0, normalmap = 0, height_map = 0;
  int width = 0, height = 0;
  ~GpuSample() {
    glDeleteTextures(1, &albedo);
    glDeleteTextures(1, &normalmap);
    glDeleteTextures(1, &height_map);
  }
};

struct Renderer::GpuMesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei index_count = 0;
  int64_t triangles = 0;
  int segments = 0;
  ~GpuMesh() {
    glDeleteVertexArrays(1, &vao);
    glDeleteBuffers(1, &vbo);
    glDeleteBuffers(1, &ibo);
  }
  void Draw() const {
    glBindVertexArray(vao);
    glDrawElements(GL_TRIANGLE_STRIP, index_count, GL_UNSIGNED_INT, nullptr);
  }
};

// The shaded pass draws into a multisampled FBO and resolves into a single-sampled one to read.
struct Renderer::Targets {
  int width = 0, height = 0, samples = 0;
  GLuint draw_fbo = 0, draw_color = 0, draw_depth = 0;
  GLuint resolve_fbo = 0, resolve_color = 0;
  ~Targets() {
    glDeleteFramebuffers(1, &draw_fbo);
    glDeleteFramebuffers(1, &resolve_fbo);
    glDeleteRenderbuffers(1, &draw_color);
    glDeleteRenderbuffers(1, &draw_depth);
    glDeleteRenderbuffers(1, &resolve_color);
  }
};

Renderer::Renderer() {
  depth_program_ = std::make_unique<ShaderProgram>("depth", DepthVertexShader(), DepthFragmentShader());
  shadow_maps_ = std::make_unique<ShadowMaps>();
  glEnable(GL_PRIMITIVE_RESTART);
  glPrimitiveRestartIndex(kPrimitiveRestart);
}

Renderer::~Renderer() = default;

ShaderProgram& Renderer::SceneProgram(ShadingMode mode, bool specular) {
  auto& program = scene_programs_[{static_cast<int>(mode), specular}];
  if (!program) {
    program = std::make_unique<ShaderProgram>("scene/" + std::string(kShadingModeNames.Name(mode)),
                                              SceneVertexShader(),
                                              SceneFragmentShader(static_cast<int>(mode), specular));
    program->Use();
    // Distinct units: samplers of different types may not share one.
    glUniform1i(program->Uniform("u_albedo"), 0);
    glUniform1i(program->Uniform("u_normalmap"), 1);
    glUniform1i(program->Uniform("u_shadow_maps"), 2);
    glUniform1i(program->Uniform("u_height"), 3);
  }
  return *program;
}

Renderer::GpuSample& Renderer::Textures(const SampleMaps& maps, RenderTimings* timings) {
  const std::string key = maps.key();
  for (auto it = samples_.begin(); it != samples_.end(); ++it) {
    if (it->first == key) {
      samples_.splice(samples_.begin(), samples_, it);
      return *samples_.front().second;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  auto sample = std::make_unique<GpuSample>();
  sample->albedo = UploadTexture(maps.albedo);
  sample->normalmap = UploadTexture(maps.normalmap);
  // Software rasterisers filter RGBA8 in 8-bit fixed point, which steps the interpolated height
  // in 1/255 of its range; the marches read the same heights from a 16-bit copy instead
  // (measured: 0.3-2 dB closer to the CPU reference).
  cv::Mat alpha, height16;
  cv::extractChannel(maps.normalmap, alpha, 3);
  alpha.convertTo(height16, CV_16U, 257.0);
  sample->height_map = UploadTexture(height16);
  sample->width = maps.albedo.cols;
  sample->height = maps.albedo.rows;
  samples_.emplace_front(key, std::move(sample));
  if (samples_.size() > kResidentSamples) samples_.pop_back();
  timings->upload_ms = Ms(start);
  return *samples_.front().second;
}

const Model& Renderer::ModelFor(Geometry geometry, double aspect) {
  // Only the plane's shape depends on the aspect, but every tile size does.
  const auto key = std::make_pair(static_cast<int>(geometry), aspect);
  auto it = models_.find(key);
  if (it == models_.end()) {
    if (models_.size() > 64) models_.clear();
    it = models_.emplace(key, BuildModel(geometry, aspect)).first;
  }
  return it->second;
}

Renderer::GpuMesh& Renderer::MeshFor(const Scene& scene, const Model& model, const CameraView& view,
                                     RenderTimings* timings) {
  ViewScale scale;
  scale.orthographic = view.orthographic;
  scale.pixels_per_unit = scene.height / (2 * view.ortho_half_size.y);
  scale.eye = view.eye;
  scale.focal_px = scene.height / (2 * view.tan_half_fov);
  TessellationOptions options;
  options.tolerance_px = scene.tessellation_tolerance_px;
  const auto segments = ChooseSegments(model, scale, options);
  std::string key = std::to_string(static_cast<int>(model.geometry)) + "/" +
                    std::to_string(model.tile_size.x) + "/" + std::to_string(model.tile_size.y) + ":";
  for (const auto& [u, v] : segments) key += std::to_string(u) + "," + std::to_string(v) + ";";
  for (auto it = meshes_.begin(); it != meshes_.end(); ++it) {
    if (it->first == key) {
      meshes_.splice(meshes_.begin(), meshes_, it);
      return *meshes_.front().second;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  const Mesh mesh = Tessellate(model, segments);
  auto gpu = std::make_unique<GpuMesh>();
  glGenVertexArrays(1, &gpu->vao);
  glBindVertexArray(gpu->vao);
  glGenBuffers(1, &gpu->vbo);
  glBindBuffer(GL_ARRAY_BUFFER, gpu->vbo);
  glBufferData(GL_ARRAY_BUFFER, mesh.vertices.size() * sizeof(Vertex), mesh.vertices.data(),
               GL_STATIC_DRAW);
  glGenBuffers(1, &gpu->ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu->ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, mesh.indices.size() * sizeof(uint32_t), mesh.indices.data(),
               GL_STATIC_DRAW);
  const struct {
    int size;
    size_t offset;
  } attributes[] = {{3, offsetof(Vertex, position)}, {3, offsetof(Vertex, normal)},
                    {3, offsetof(Vertex, tangent)}, {3, offsetof(Vertex, up)},
                    {2, offsetof(Vertex, tex)}};
  for (GLuint i = 0; i < 5; ++i) {
    glEnableVertexAttribArray(i);
    glVertexAttribPointer(i, attributes[i].size, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                          reinterpret_cast<const void*>(attributes[i].offset));
  }
  glBindVertexArray(0);
  gpu->index_count = static_cast<GLsizei>(mesh.indices.size());
  gpu->triangles = mesh.triangles;
  gpu->segments = mesh.segments;
  meshes_.emplace_front(key, std::move(gpu));
  if (meshes_.size() > kResidentMeshes) meshes_.pop_back();
  timings->geometry_ms = Ms(start);
  return *meshes_.front().second;
}

void Renderer::PrepareTargets(int width, int height, int samples) {
  if (targets_ && targets_->width == width && targets_->height == height && targets_->samples == samples)
    return;
  targets_.reset();
  auto t = std::make_unique<Targets>();
  t->width = width;
  t->height = height;
  t->samples = samples;
  glGenRenderbuffers(1, &t->draw_color);
  glBindRenderbuffer(GL_RENDERBUFFER, t->draw_color);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_RGBA8, width, height);
  glGenRenderbuffers(1, &t->draw_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, t->draw_depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_DEPTH_COMPONENT24,
                                   width, height);
  glGenFramebuffers(1, &t->draw_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, t->draw_fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->draw_color);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t->draw_depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("render framebuffer incomplete (" + std::to_string(width) + "x" +
                             std::to_string(height) + ", " + std::to_string(samples) + " samples)");
  glGenRenderbuffers(1, &t->resolve_color);
  glBindRenderbuffer(GL_RENDERBUFFER, t->resolve_color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glGenFramebuffers(1, &t->resolve_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, t->resolve_fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->resolve_color);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("resolve framebuffer incomplete");
  targets_ = std::move(t);
}

RenderOutput Renderer::Render(const Scene& scene, const SampleMaps& maps,
                              const std::function<void()>& checkpoint) {
  auto check = [&] {
    if (checkpoint) checkpoint();
  };
  RenderOutput out;
  check();
  // Clears write only through the masks; a render that failed after the depth pre-pass set them
  // would otherwise leave them off.
  glDepthMask(GL_TRUE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  GpuSample& sample = Textures(maps, &out.timings);
  const double aspect = static_cast<double>(sample.width) / sample.height;
  const Model& model = ModelFor(scene.geometry, aspect);
  const CameraView view = MakeCameraView(scene.camera, scene.width, scene.height, model.tile_size);
  GpuMesh& mesh = MeshFor(scene, model, view, &out.timings);
  out.triangles = mesh.triangles;
  out.segments = mesh.segments;

  glDisable(GL_CULL_FACE);
  if (scene.mode == ShadingMode::kReliefShadow) {
    check();
    const auto start = std::chrono::steady_clock::now();
    depth_program_->Use();
    shadow_maps_->Render(scene.lights, scene.shadow_map_size, *depth_program_, [&] { mesh.Draw(); });
    glFinish();
    out.timings.shadow_ms = Ms(start);
  }

  check();
  auto start = std::chrono::steady_clock::now();
  PrepareTargets(scene.width, scene.height, scene.samples);
  glBindFramebuffer(GL_FRAMEBUFFER, targets_->draw_fbo);
  glDrawBuffer(GL_COLOR_ATTACHMENT0);
  glViewport(0, 0, scene.width, scene.height);
  glClearColor(static_cast<float>(scene.background.r), static_cast<float>(scene.background.g),
               static_cast<float>(scene.background.b), static_cast<float>(scene.background.a));
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  if (model.closed) {
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
  }

  const glm::mat4 view_projection(view.projection * view.view);
  // Relief modes: a depth-only pass first, so the costly relief shader runs once per pixel, for
  // the visible surface only (the shaded pass writes no depth, so the rasteriser tests LEQUAL
  // against the pre-pass before it shades; both vertex shaders declare gl_Position invariant).
  const bool depth_prepass = scene.mode >= ShadingMode::kRelief;
  if (depth_prepass) {
    depth_program_->Use();
    glUniformMatrix4fv(depth_program_->Uniform("u_view_projection"), 1, GL_FALSE, glm::value_ptr(view_projection));
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    mesh.Draw();
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);
  }

  ShaderProgram& p = SceneProgram(scene.mode, scene.specular);
  p.Use();
  glUniformMatrix4fv(p.Uniform("u_view_projection"), 1, GL_FALSE, glm::value_ptr(view_projection));
  glUniform1f(p.Uniform("u_shininess"), static_cast<float>(scene.shininess));
  glUniform1f(p.Uniform("u_specular_strength"), static_cast<float>(scene.specular_strength));
  glUniform1f(p.Uniform("u_ambient"), static_cast<float>(scene.ambient));
  glUniform1i(p.Uniform("u_linear"), scene.linear);
  glUniform1i(p.Uniform("u_orthographic"), view.orthographic);
  SetVec3(p.Uniform("u_eye"), view.eye);
  SetVec3(p.Uniform("u_view_direction"), view.forward);
  // Texels per world unit of Vertex::tex: a tile (the plane's side at tiling 1) holds the map.
  glUniform2f(p.Uniform("u_texels_per_unit"),
              static_cast<float>(scene.tiling * sample.width / model.tile_size.x),
              static_cast<float>(scene.tiling * sample.height / model.tile_size.y));
  glUniform2f(p.Uniform("u_map_size"), static_cast<float>(sample.width), static_cast<float>(sample.height));
  glUniform2f(p.Uniform("u_tile_centre"), sample.width / 2.0f, sample.height / 2.0f);
  const double angle = glm::radians(scene.rotation_deg);
  const float c = static_cast<float>(std::cos(angle)), s = static_cast<float>(std::sin(angle));
  const float unrotate[4] = {c, -s, s, c};  // column-major R(-angle)
  glUniformMatrix2fv(p.Uniform("u_unrotate"), 1, GL_FALSE, unrotate);
  glUniform1f(p.Uniform("u_depth_range"), static_cast<float>(maps.height_scale * scene.relief_scale));
  glUniform1f(p.Uniform("u_relief_scale"), static_cast<float>(scene.relief_scale));
  // An exaggerated relief has proportionally steeper slopes and sharper ridges: sample it as
  // densely relative to its features.
  glUniform1f(p.Uniform("u_steps_per_texel"),
              static_cast<float>(scene.steps.steps_per_texel * std::max(1.0, scene.relief_scale)));
  glUniform1i(p.Uniform("u_min_steps"), scene.steps.min_steps);
  glUniform1i(p.Uniform("u_max_steps"), scene.steps.max_steps);
  glUniform1i(p.Uniform("u_binary_steps"), scene.steps.binary_steps);
  const int light_count = std::min<int>(static_cast<int>(scene.lights.size()), kMaxLights);
  glUniform1i(p.Uniform("u_light_count"), light_count);
  for (int i = 0; i < light_count; ++i) {
    const SceneLight& l = scene.lights[i];
    glUniform4f(p.Uniform(Indexed("u_lights", i)), static_cast<float>(l.vector.x),
                static_cast<float>(l.vector.y), static_cast<float>(l.vector.z), l.point ? 1.f : 0.f);
    SetVec3(p.Uniform(Indexed("u_light_colors", i)), l.color);
    glUniform1f(p.Uniform(Indexed("u_light_reference2", i)), static_cast<float>(glm::dot(l.vector, l.vector)));
    if (scene.mode == ShadingMode::kReliefShadow)
      glUniformMatrix4fv(p.Uniform(Indexed("u_shadow_matrices", i)), 1, GL_FALSE,
                         glm::value_ptr(shadow_maps_->matrices()[i]));
  }
  glUniform1f(p.Uniform("u_shadow_texel"), 1.0f / shadow_maps_->size());
  // 1.5 shadow-map texels of the orthographic map's 2.1-unit side.
  glUniform1f(p.Uniform("u_shadow_normal_offset"), 1.5f * 2.1f / shadow_maps_->size());
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, sample.albedo);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, sample.normalmap);
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D_ARRAY, shadow_maps_->texture());
  glActiveTexture(GL_TEXTURE3);
  glBindTexture(GL_TEXTURE_2D, sample.height_map);
  glActiveTexture(GL_TEXTURE0);
  mesh.Draw();
  glFinish();
  out.timings.draw_ms = Ms(start);

  check();
  start = std::chrono::steady_clock::now();
  glBindFramebuffer(GL_READ_FRAMEBUFFER, targets_->draw_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, targets_->resolve_fbo);
  glBlitFramebuffer(0, 0, scene.width, scene.height, 0, 0, scene.width, scene.height,
                    GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, targets_->resolve_fbo);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  cv::Mat bottom_up(scene.height, scene.width, CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, scene.width, scene.height, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data);
  cv::flip(bottom_up, out.rgba, 0);  // GL's row 0 is the bottom
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  out.timings.readback_ms = Ms(start);
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) throw std::runtime_error("OpenGL error " + std::to_string(error) + " while rendering");
  return out;
}

}  // namespace textile::render
