#pragma once

#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "indexer/core/enum_names.h"
#include "render/bezier_patch.h"

namespace textile::render {

// The geometry library (docs/render.md, "What is drawn"): every model is made of bicubic Bezier
// patches and is scaled to fit the unit sphere at the origin, z up.
enum class Geometry { kPlane, kSheet, kCylinder, kSphere, kTorus, kTeapot };
inline constexpr auto kGeometryNames = MakeEnumNames<Geometry>(
    "geometry", {{Geometry::kPlane, "plane"}, {Geometry::kSheet, "sheet"}, {Geometry::kCylinder, "cylinder"},
                 {Geometry::kSphere, "sphere"}, {Geometry::kTorus, "torus"}, {Geometry::kTeapot, "teapot"}});

// A patch and where it lies on the texture, in world units: texture point (u, v) is
// tex_origin + (u * tex_extent.x, v * tex_extent.y), +v being "up" on the texture (towards row 0
// of the maps). The renderer divides by the size of one tile.
struct Patch {
  BezierPatch bezier;
  glm::dvec2 tex_origin;
  glm::dvec2 tex_extent;
};

struct Model {
  Geometry geometry;
  std::vector<Patch> patches;
  bool closed = false;  // closed surfaces cull back faces; open ones (plane, sheet, cylinder) show both
  // World size of the plane's sides for this map aspect: one tile of the texture at tiling 1 on
  // every geometry, so texels have the same size everywhere.
  glm::dvec2 tile_size;
};

// aspect = map width / height (the plane takes the map's shape, corners on the unit circle).
Model BuildModel(Geometry geometry, double aspect = 1.0);

}  // namespace textile::render
