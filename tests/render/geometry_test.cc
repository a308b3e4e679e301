#include "render/geometry.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <gtest/gtest.h>

#include "render/bezier_patch.h"
#include "render/teapot_data.h"
#include "render/tessellation.h"

namespace textile::render {
namespace {

class EveryGeometry : public ::testing::TestWithParam<std::string> {};

// Whether the boxes around two patches' control points meet (patches inside their hulls).
bool HullsTouch(const BezierPatch& a, const BezierPatch& b) {
  glm::dvec3 alo(1e9), ahi(-1e9), blo(1e9), bhi(-1e9);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      alo = glm::min(alo, a.control(i, j));
      ahi = glm::max(ahi, a.control(i, j));
      blo = glm::min(blo, b.control(i, j));
      bhi = glm::max(bhi, b.control(i, j));
    }
  return glm::all(glm::lessThanEqual(alo, bhi + 1e-9)) && glm::all(glm::lessThanEqual(blo, ahi + 1e-9));
}

// Distance from p to the patch's four boundary curves: a coarse scan, then golden-section
// refinement around the best sample.
double DistanceToBoundary(const BezierPatch& patch, const glm::dvec3& p) {
  double best = 1e9;
  for (int edge = 0; edge < 4; ++edge) {
    auto at = [&](double t) {
      const glm::dvec2 uv = edge == 0 ? glm::dvec2(t, 0) : edge == 1 ? glm::dvec2(t, 1) : edge == 2 ? glm::dvec2(0, t) : glm::dvec2(1, t);
      return glm::length(patch.Position(uv.x, uv.y) - p);
    };
    double t_best = 0, d_best = 1e9;
    for (int k = 0; k <= 64; ++k)
      if (at(k / 64.0) < d_best) d_best = at(t_best = k / 64.0);
    double lo = std::max(0.0, t_best - 1 / 64.0), hi = std::min(1.0, t_best + 1 / 64.0);
    for (int k = 0; k < 60; ++k) {
      const double m1 = lo + (hi - lo) * 0.382, m2 = lo + (hi - lo) * 0.618;
      (at(m1) < at(m2) ? hi : lo) = at(m1) < at(m2) ? m2 : m1;
    }
    best = std::min({best, d_best, at((lo + hi) / 2)});
  }
  return best;
}

// Every model fits the unit sphere at the origin and touches it (scaled to fit, not smaller).
TEST_P(EveryGeometry, FitsTheUnitSphere) {
  const Model model = BuildModel(kGeometryNames.Parse(GetParam()));
  double farthest = 0;
  for (const Patch& patch : model.patches)
    for (int j = 0; j <= 20; ++j)
      for (int i = 0; i <= 20; ++i)
        farthest = std::max(farthest, glm::length(patch.bezier.Position(i / 20.0, j / 20.0)));
  EXPECT_LE(farthest, 1 + 1e-6);
  EXPECT_GE(farthest, 0.99);
}

// The analytic frame: du, dv agree with finite differences, the normal is their unit cross
// product, and the texture frame (Vertex::tangent, up) is du, dv over the patch's texture extent.
TEST_P(EveryGeometry, TangentFramesAreAnalytic) {
  const Model model = BuildModel(kGeometryNames.Parse(GetParam()));
  constexpr double h = 1e-6;
  for (const Patch& patch : model.patches) {
    for (double u : {0.2, 0.5, 0.9}) {
      for (double v : {0.3, 0.7}) {
        const SurfacePoint s = patch.bezier.Evaluate(u, v);
        const glm::dvec3 du = (patch.bezier.Position(u + h, v) - patch.bezier.Position(u - h, v)) / (2 * h);
        const glm::dvec3 dv = (patch.bezier.Position(u, v + h) - patch.bezier.Position(u, v - h)) / (2 * h);
        EXPECT_LT(glm::length(du - s.du), 1e-6 * (1 + glm::length(du)));
        EXPECT_LT(glm::length(dv - s.dv), 1e-6 * (1 + glm::length(dv)));
        EXPECT_NEAR(glm::length(s.normal), 1, 1e-12);
        EXPECT_NEAR(glm::dot(s.normal, glm::normalize(glm::cross(s.du, s.dv))), 1, 1e-9);
      }
    }
  }
}

// Closed models enclose a positive volume with outward normals (divergence theorem:
// V = 1/3 sum of p . n dA); the teapot is closed up to its spout's mouth and the lid's gap.
TEST_P(EveryGeometry, NormalsFaceOutwards) {
  const Model model = BuildModel(kGeometryNames.Parse(GetParam()));
  if (model.geometry == Geometry::kPlane || model.geometry == Geometry::kSheet ||
      model.geometry == Geometry::kCylinder) {
    // Open surfaces: the plane and the cloth face up on top, the sleeve outwards.
    const SurfacePoint s = model.patches[model.geometry == Geometry::kSheet ? 27 : 0].bezier.Evaluate(0.5, 0.5);
    if (model.geometry == Geometry::kCylinder) {
      EXPECT_GT(glm::dot(s.normal, glm::dvec3(s.position.x, s.position.y, 0)), 0);
    } else {
      EXPECT_GT(s.normal.z, 0.9);
    }
    return;
  }
  double volume = 0;
  constexpr int n = 24;
  for (const Patch& patch : model.patches)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const SurfacePoint s = patch.bezier.Evaluate((i + 0.5) / n, (j + 0.5) / n);
        volume += glm::dot(s.position, glm::cross(s.du, s.dv)) / (3.0 * n * n);
      }
  EXPECT_GT(volume, 0.1);
  if (model.geometry == Geometry::kSphere) {
    EXPECT_NEAR(volume, 4 * M_PI / 3, 0.005 * 4 * M_PI / 3);
  }
  if (model.geometry == Geometry::kTorus) {
    EXPECT_NEAR(volume, 2 * M_PI * M_PI * 0.7 * 0.3 * 0.3, 0.005 * 2 * M_PI * M_PI * 0.7 * 0.3 * 0.3);
  }
}

// Shared patch edges are split alike: every boundary vertex of the mesh lies on a vertex of each
// neighbour (no T-junctions, so no cracks), and the model needs more triangles close up.
TEST_P(EveryGeometry, TessellationIsCrackFreeAndFollowsTheView) {
  const Model model = BuildModel(kGeometryNames.Parse(GetParam()));
  ViewScale near_view, far_view;
  near_view.eye = {0, -2, 1};
  far_view.eye = {0, -20, 10};
  near_view.focal_px = far_view.focal_px = 800;
  const auto near_segments = ChooseSegments(model, near_view);
  const Mesh near = Tessellate(model, near_segments), far = Tessellate(model, ChooseSegments(model, far_view));
  EXPECT_GE(near.triangles, far.triangles);
  if (model.geometry != Geometry::kPlane) {
    EXPECT_GT(near.triangles, 2 * far.triangles);
  }
  for (size_t a = 0; a < model.patches.size(); ++a) {
    for (size_t b = 0; b < model.patches.size(); ++b) {
      if (a == b || !HullsTouch(model.patches[a].bezier, model.patches[b].bezier)) continue;
      const auto [nu, nv] = near_segments[a];
      const auto [mu, mv] = near_segments[b];
      for (int i = 0; i <= nu; ++i) {
        for (int j = 0; j <= nv; ++j) {
          if (i != 0 && j != 0 && i != nu && j != nv) continue;
          const glm::dvec3 p = model.patches[a].bezier.Position(double(i) / nu, double(j) / nv);
          // A vertex of a's boundary that lies on b's boundary must be a vertex of b's grid.
          if (DistanceToBoundary(model.patches[b].bezier, p) > 1e-7) continue;
          double on_grid = 1e9;
          for (int k = 0; k <= mu; ++k)
            for (int l = 0; l <= mv; ++l)
              if (k == 0 || l == 0 || k == mu || l == mv)
                on_grid = std::min(on_grid, glm::length(model.patches[b].bezier.Position(double(k) / mu, double(l) / mv) - p));
          EXPECT_LT(on_grid, 1e-6) << GetParam() << ": a vertex of patch " << a << " is a T-junction on patch " << b;
        }
      }
    }
  }
}

// On screen the triangles stay within the tolerance of the surface (1 px by default) and not far
// inside it: the model has the triangles the view needs, not many more.
TEST_P(EveryGeometry, TessellationErrorOnScreenIsNearTheTolerance) {
  const Model model = BuildModel(kGeometryNames.Parse(GetParam()));
  if (model.geometry == Geometry::kPlane) return;  // exact with two triangles
  ViewScale view;
  view.eye = {1.2, -2.6, 1.6};
  view.focal_px = 800;
  const TessellationOptions options;
  const auto segments = ChooseSegments(model, view, options);
  double worst_px = 0;
  for (size_t p = 0; p < model.patches.size(); ++p) {
    const BezierPatch& b = model.patches[p].bezier;
    const auto [nu, nv] = segments[p];
    for (int j = 0; j < nv; ++j) {
      for (int i = 0; i < nu; ++i) {
        auto at = [&](double a, double c) { return b.Position(a / nu, c / nv); };
        // Midpoints of the cell's diagonal (where the strip splits it) and of its two edges.
        const double errors[] = {glm::length(at(i + 0.5, j + 0.5) - (at(i, j) + at(i + 1, j + 1)) / 2.0),
                                 glm::length(at(i + 0.5, j) - (at(i, j) + at(i + 1, j)) / 2.0),
                                 glm::length(at(i, j + 0.5) - (at(i, j) + at(i, j + 1)) / 2.0)};
        const double pixels_per_unit = view.focal_px / glm::length(at(i + 0.5, j + 0.5) - view.eye);
        for (double e : errors) worst_px = std::max(worst_px, e * pixels_per_unit);
      }
    }
  }
  EXPECT_LE(worst_px, options.tolerance_px);
  EXPECT_GE(worst_px, 0.25 * options.tolerance_px) << "over-tessellated";
}

INSTANTIATE_TEST_SUITE_P(Models, EveryGeometry, ::testing::ValuesIn(kGeometryNames.Names()));

TEST(Geometry, NamesRoundTripAndUnknownNamesAreRefused) {
  for (const std::string& name : kGeometryNames.Names()) EXPECT_EQ(kGeometryNames.Name(kGeometryNames.Parse(name)), name);
  EXPECT_THROW(kGeometryNames.Parse("cube"), std::invalid_argument);
}

TEST(Geometry, TheTeapotIsNewells32Patches) {
  EXPECT_EQ(BuildModel(Geometry::kTeapot).patches.size(), 32u);
  // Spot checks of the data: the rim's first point and the bottom's centre.
  EXPECT_FLOAT_EQ(kTeapotVertices[0][0], 1.4f);
  EXPECT_FLOAT_EQ(kTeapotVertices[0][2], 2.4f);
  EXPECT_EQ(kTeapotPatches[28][0], 269);
  EXPECT_FLOAT_EQ(kTeapotVertices[269][2], 0.0f);
}

TEST(Geometry, ThePlaneTakesTheMapsAspectWithCornersOnTheUnitCircle) {
  const Model model = BuildModel(Geometry::kPlane, 612.0 / 512.0);
  EXPECT_NEAR(model.tile_size.x / model.tile_size.y, 612.0 / 512.0, 1e-12);
  EXPECT_NEAR(glm::length(model.tile_size / 2.0), 1, 1e-12);
  const Mesh mesh = Tessellate(model, ChooseSegments(model, ViewScale{}));
  EXPECT_EQ(mesh.triangles, 2);  // flat: one quad
}

// The bicubic Hermite fit reproduces a cubic surface exactly.
TEST(BezierPatch, FitReproducesCubics) {
  auto f = [](double u, double v) { return glm::dvec3(u * u * u - v, u * v * v, 2 * u - v * v * v); };
  const BezierPatch patch = BezierPatch::Fit(f, -1, 1, 0, 2);
  for (double s : {0.0, 0.3, 1.0})
    for (double t : {0.0, 0.6, 1.0}) {
      const glm::dvec3 p = patch.Position(s, t), q = f(-1 + 2 * s, 2 * t);
      EXPECT_LT(glm::length(p - q), 1e-6);
    }
}

// A pole (a collapsed row, as on the teapot's lid) still gets a unit normal.
TEST(BezierPatch, PolesHaveUsableFrames) {
  std::array<glm::dvec3, 16> c;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) c[4 * j + i] = j == 0 ? glm::dvec3(0, 0, 1) : glm::dvec3(i - 1.5, j, 1 - 0.1 * j);
  const SurfacePoint s = BezierPatch(c).Evaluate(0.5, 0.0);
  EXPECT_NEAR(glm::length(s.normal), 1, 1e-12);
  EXPECT_GT(glm::length(s.du), 0);
}

}  // namespace
}  // namespace textile::render
