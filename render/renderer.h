#pragma once

#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "render/geometry.h"
#include "render/sample_maps.h"
#include "render/scene.h"

namespace textile::render {

class ShaderProgram;
class ShadowMaps;

struct RenderTimings {
  double upload_ms = 0;    // textures + mipmaps (0 when the sample was resident)
  double geometry_ms = 0;  // tessellation + vertex upload (0 when the mesh was cached)
  double shadow_ms = 0;
  double draw_ms = 0;
  double readback_ms = 0;
};

struct RenderOutput {
  cv::Mat rgba;  // CV_8UC4, row 0 at the top
  int64_t triangles = 0;
  int segments = 0;
  RenderTimings timings;
};

// The OpenGL renderer of one context: uploads a sample's maps as mipmapped, repeating textures,
// tessellates the scene's geometry for its camera, draws the shadow maps when the mode needs
// them, then the shaded pass into a (multisampled) FBO, and reads the image back. Textures and
// meshes stay resident between calls (small LRU caches). Needs the context current on the calling
// thread for its whole life.
class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // `checkpoint` runs between passes and may throw to abandon the render (a passed deadline).
  RenderOutput Render(const Scene& scene, const SampleMaps& maps,
                      const std::function<void()>& checkpoint = {});

 private:
  struct GpuSample;
  struct GpuMesh;
  struct Targets;
  GpuSample& Textures(const SampleMaps& maps, RenderTimings* timings);
  GpuMesh& MeshFor(const Scene& scene, const Model& model, const struct CameraView& view,
                   RenderTimings* timings);
  const Model& ModelFor(Geometry geometry, double aspect);
  void PrepareTargets(int width, int height, int samples);

  ShaderProgram& SceneProgram(ShadingMode mode, bool specular);

  std::map<std::pair<int, bool>, std::unique_ptr<ShaderProgram>> scene_programs_;
  std::unique_ptr<ShaderProgram> depth_program_;
  std::unique_ptr<ShadowMaps> shadow_maps_;
  std::unique_ptr<Targets> targets_;
  std::list<std::pair<std::string, std::unique_ptr<GpuSample>>> samples_;  // most recent first
  std::list<std::pair<std::string, std::unique_ptr<GpuMesh>>> meshes_;
  std::map<std::pair<int, double>, Model> models_;
};

}  // namespace textile::render
