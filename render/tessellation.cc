#include "render/tessellation.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/geometric.hpp>

namespace textile::render {
namespace {

int Segments(double bound, double pixels_per_unit, const TessellationOptions& options) {
  const double n = std::ceil(std::sqrt(bound * pixels_per_unit / (4 * options.tolerance_px)));
  return std::clamp(static_cast<int>(n), 1, options.max_segments);
}

// Union-find over (patch, direction) counters.
int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// The boundary curve of a patch: edge 0 v = 0, 1 u = 1, 2 v = 1, 3 u = 0 (control points in
// parameter order).
std::array<glm::dvec3, 4> Edge(const BezierPatch& b, int edge) {
  std::array<glm::dvec3, 4> c;
  for (int k = 0; k < 4; ++k) {
    switch (edge) {
      case 0: c[k] = b.control(k, 0); break;
      case 1: c[k] = b.control(3, k); break;
      case 2: c[k] = b.control(k, 3); break;
      default: c[k] = b.control(0, k); break;
    }
  }
  return c;
}

bool SameCurve(const std::array<glm::dvec3, 4>& a, const std::array<glm::dvec3, 4>& b) {
  constexpr double kEpsilon = 1e-9;
  bool forward = true, backward = true;
  for (int k = 0; k < 4; ++k) {
    forward = forward && glm::length(a[k] - b[k]) < kEpsilon;
    backward = backward && glm::length(a[k] - b[3 - k]) < kEpsilon;
  }
  return forward || backward;
}

void Store(float out[3], const glm::dvec3& v) {
  out[0] = static_cast<float>(v.x);
  out[1] = static_cast<float>(v.y);
  out[2] = static_cast<float>(v.z);
}

}  // namespace

std::vector<std::pair<int, int>> ChooseSegments(const Model& model, const ViewScale& view,
                                                const TessellationOptions& options) {
  std::vector<std::pair<int, int>> segments;
  for (const Patch& patch : model.patches) {
    const BezierPatch& b = patch.bezier;
    double pixels_per_unit = view.pixels_per_unit;
    if (!view.orthographic) {
      double distance = 1e300;
      for (int j = 0; j <= 4; ++j)
        for (int i = 0; i <= 4; ++i)
          distance = std::min(distance, glm::length(b.Position(i / 4.0, j / 4.0) - view.eye));
      pixels_per_unit = view.focal_px / std::max(distance, 0.05);
    }
    const BezierPatch::Curvature m = b.MaxSecondDerivatives();
    segments.emplace_back(Segments(m.uu + m.uv, pixels_per_unit, options),
                          Segments(m.vv + m.uv, pixels_per_unit, options));
  }
  // Patches that share a boundary curve must split it alike, or the mesh cracks at T-junctions:
  // counter 2p is patch p's n_u (its v = 0 and v = 1 edges), 2p + 1 its n_v (u = 0 and u = 1).
  // Counters joined by a shared edge take the largest count of their class.
  const int n = static_cast<int>(model.patches.size());
  std::vector<int> parent(2 * n);
  for (int i = 0; i < 2 * n; ++i) parent[i] = i;
  for (int a = 0; a < n; ++a) {
    for (int ea = 0; ea < 4; ++ea) {
      const auto curve = Edge(model.patches[a].bezier, ea);
      if (glm::length(curve[0] - curve[3]) + glm::length(curve[1] - curve[2]) < 1e-12) continue;  // a pole
      for (int b = a + 1; b < n; ++b)
        for (int eb = 0; eb < 4; ++eb)
          if (SameCurve(curve, Edge(model.patches[b].bezier, eb)))
            parent[Find(parent, 2 * a + (ea % 2))] = Find(parent, 2 * b + (eb % 2));
    }
  }
  std::vector<int> largest(2 * n, 0);
  for (int i = 0; i < 2 * n; ++i) {
    const int count = i % 2 ? segments[i / 2].second : segments[i / 2].first;
    largest[Find(parent, i)] = std::max(largest[Find(parent, i)], count);
  }
  for (int p = 0; p < n; ++p)
    segments[p] = {largest[Find(parent, 2 * p)], largest[Find(parent, 2 * p + 1)]};
  return segments;
}

Mesh Tessellate(const Model& model, const std::vector<std::pair<int, int>>& segments) {
  Mesh mesh;
  for (size_t p = 0; p < model.patches.size(); ++p) {
    const Patch& patch = model.patches[p];
    const auto [nu, nv] = segments[p];
    const uint32_t base = static_cast<uint32_t>(mesh.vertices.size());
    for (int j = 0; j <= nv; ++j) {
      for (int i = 0; i <= nu; ++i) {
        const double u = static_cast<double>(i) / nu, v = static_cast<double>(j) / nv;
        const SurfacePoint s = patch.bezier.Evaluate(u, v);
        Vertex vertex;
        Store(vertex.position, s.position);
        Store(vertex.normal, s.normal);
        Store(vertex.tangent, s.du / patch.tex_extent.x);
        Store(vertex.up, s.dv / patch.tex_extent.y);
        vertex.tex[0] = static_cast<float>(patch.tex_origin.x + u * patch.tex_extent.x);
        vertex.tex[1] = static_cast<float>(patch.tex_origin.y + v * patch.tex_extent.y);
        mesh.vertices.push_back(vertex);
      }
    }
    // One strip per row: (i, j+1), (i, j), ... keeps counter-clockwise winding for du x dv.
    for (int j = 0; j < nv; ++j) {
      for (int i = 0; i <= nu; ++i) {
        mesh.indices.push_back(base + (j + 1) * (nu + 1) + i);
        mesh.indices.push_back(base + j * (nu + 1) + i);
      }
      mesh.indices.push_back(kPrimitiveRestart);
      mesh.triangles += 2 * nu;
    }
    mesh.segments += nu + nv;
  }
  return mesh;
}

}  // namespace textile::render
