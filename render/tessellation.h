#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "render/geometry.h"

namespace textile::render {

// One vertex of the tessellated surface, as the vertex shader reads it.
struct Vertex {
  float position[3];
  float normal[3];   // unit du x dv
  float tangent[3];  // dp/ds: world units per world unit of texture along s (texture x)
  float up[3];       // dp/dt: along the texture's "up" (towards row 0 of the maps)
  float tex[2];      // texture position in world units (Patch::tex_origin + extent * (u, v))
};

constexpr uint32_t kPrimitiveRestart = 0xFFFFFFFFu;

// Triangle strips (one per row of a patch's parameter grid, separated by kPrimitiveRestart).
struct Mesh {
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;
  int64_t triangles = 0;
  int segments = 0;  // sum over patches of segments along u and v
};

// Where the model is seen from: how many pixels one world unit covers near each patch.
struct ViewScale {
  bool orthographic = false;
  double pixels_per_unit = 0;  // orthographic
  glm::dvec3 eye{0, 0, 3};     // perspective: the camera position
  double focal_px = 500;       // perspective: image height / 2 / tan(fov / 2)
};

struct TessellationOptions {
  double tolerance_px = 1.0;  // largest distance between surface and triangles, on screen
  int max_segments = 64;      // per patch and direction
};

// Segments (u, v) per patch. The distance between a patch and its piecewise-linear interpolant
// on an n_u x n_v grid is at most (M_uu / n_u^2 + 2 M_uv / (n_u n_v) + M_vv / n_v^2) / 8
// (Filip, Magedson & Markot 1986, "Surface algorithms using bounds on derivatives"), with M the
// largest second derivatives (BezierPatch::MaxSecondDerivatives); n_u = ceil(sqrt((M_uu + M_uv) s
// / (4 tol))) (and v alike) keeps it under tol / s for s pixels per world unit at the patch's
// nearest point. A flat patch gets one quad, a patch far away or small on screen few, a strongly
// curved near one many.
std::vector<std::pair<int, int>> ChooseSegments(const Model& model, const ViewScale& view,
                                                const TessellationOptions& options = {});

Mesh Tessellate(const Model& model, const std::vector<std::pair<int, int>>& segments);

}  // namespace textile::render
