#include "render/geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "render/teapot_data.h"

namespace textile::render {
namespace {

constexpr double kPi = std::numbers::pi;

// Patches of a smooth parametric surface f over [u0, u1] x [v0, v1] split nu x nv (a bicubic
// Hermite patch follows a circular arc of 45 degrees within 0.2 % of its radius, of 90 degrees
// only within 2.4 %, hence 8 patches around the round models). Texture
// coordinates follow the parameters, scaled so one unit of texture is one world unit of mean arc
// length: continuous across every patch boundary (and around closed rings).
std::vector<Patch> ParametricPatches(const std::function<glm::dvec3(double, double)>& f, double u0,
                                     double u1, int nu, double v0, double v1, int nv) {
  // Mean arc length per unit parameter along u and v, by sampling.
  constexpr int kSamples = 64;
  double length_u = 0, length_v = 0;
  for (int a = 0; a <= 8; ++a) {
    const double fixed_v = v0 + (v1 - v0) * a / 8.0, fixed_u = u0 + (u1 - u0) * a / 8.0;
    for (int k = 0; k < kSamples; ++k) {
      const double t0 = static_cast<double>(k) / kSamples, t1 = static_cast<double>(k + 1) / kSamples;
      length_u += glm::length(f(u0 + (u1 - u0) * t1, fixed_v) - f(u0 + (u1 - u0) * t0, fixed_v));
      length_v += glm::length(f(fixed_u, v0 + (v1 - v0) * t1) - f(fixed_u, v0 + (v1 - v0) * t0));
    }
  }
  const double scale_u = length_u / 9 / (u1 - u0), scale_v = length_v / 9 / (v1 - v0);
  std::vector<Patch> patches;
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const double a0 = u0 + (u1 - u0) * i / nu, a1 = u0 + (u1 - u0) * (i + 1) / nu;
      const double b0 = v0 + (v1 - v0) * j / nv, b1 = v0 + (v1 - v0) * (j + 1) / nv;
      patches.push_back({BezierPatch::Fit(f, a0, a1, b0, b1),
                         {scale_u * (a0 - u0), scale_v * (b0 - v0)},
                         {scale_u * (a1 - a0), scale_v * (b1 - b0)}});
    }
  }
  return patches;
}

// Mean length of the patch's u (or v) curves.
double MeanLength(const BezierPatch& patch, bool along_u) {
  double total = 0;
  for (int a = 0; a <= 4; ++a) {
    glm::dvec3 previous;
    for (int k = 0; k <= 32; ++k) {
      const double s = a / 4.0, t = k / 32.0;
      const glm::dvec3 p = along_u ? patch.Position(t, s) : patch.Position(s, t);
      if (k > 0) total += glm::length(p - previous);
      previous = p;
    }
  }
  return total / 5;
}

// Newell's teapot. The rim, body and lid patches run clockwise (seen from +z) and down the
// profile; they are reversed in u and v (normal unchanged, outwards) so the texture's "up" points
// up the teapot. Their texture coordinates continue around each ring and up each stack.
std::vector<Patch> TeapotPatches() {
  std::vector<BezierPatch> bezier;
  for (const auto& indices : kTeapotPatches) {
    std::array<glm::dvec3, 16> control;
    for (int k = 0; k < 16; ++k) {
      const float* v = kTeapotVertices[indices[k]];
      control[k] = glm::dvec3(v[0], v[1], v[2]);
    }
    bezier.emplace_back(control);
  }
  std::vector<Patch> patches;
  for (const BezierPatch& b : bezier) patches.push_back({b, {0, 0}, {MeanLength(b, true), MeanLength(b, false)}});
  // Rings of four patches, each stack from the bottom ring up.
  const std::vector<std::vector<int>> stacks = {{8, 4, 0}, {24, 20}};
  for (const auto& stack : stacks) {
    double height = 0;
    for (int first : stack) {
      double around = 0;
      // Reversed in u, the ring runs counter-clockwise in the order first+3, +2, +1, +0.
      for (int k = 3; k >= 0; --k) {
        Patch& patch = patches[first + k];
        patch.bezier = patch.bezier.Reversed(true, true);
        patch.tex_extent = {MeanLength(patch.bezier, true), MeanLength(patch.bezier, false)};
        patch.tex_origin = {around, height};
        around += patch.tex_extent.x;
      }
      height += patches[first].tex_extent.y;
    }
  }
  return patches;
}

// Centres the bounding box of the surface at the origin and scales its farthest point to 1.
void FitUnitSphere(std::vector<Patch>* patches) {
  glm::dvec3 lo(1e300), hi(-1e300);
  std::vector<glm::dvec3> samples;
  for (const Patch& patch : *patches)
    for (int j = 0; j <= 40; ++j)
      for (int i = 0; i <= 40; ++i) samples.push_back(patch.bezier.Position(i / 40.0, j / 40.0));
  for (const glm::dvec3& p : samples) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const glm::dvec3 centre = (lo + hi) / 2.0;
  double radius = 0;
  for (const glm::dvec3& p : samples) radius = std::max(radius, glm::length(p - centre));
  for (Patch& patch : *patches) {
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i)
        patch.bezier.control(i, j) = (patch.bezier.control(i, j) - centre) / radius;
    patch.tex_origin /= radius;
    patch.tex_extent /= radius;
  }
}

}  // namespace

Model BuildModel(Geometry geometry, double aspect) {
  Model model;
  model.geometry = geometry;
  // The plane of this aspect with its corners on the unit circle.
  const double plane_h = 2 / std::sqrt(1 + aspect * aspect), plane_w = aspect * plane_h;
  model.tile_size = {plane_w, plane_h};
  switch (geometry) {
    case Geometry::kPlane:
      model.patches = ParametricPatches(
          [&](double u, double v) { return glm::dvec3(plane_w * (u - 0.5), plane_h * (v - 0.5), 0); },
          0, 1, 1, 0, 1, 1);
      return model;  // already fits the unit sphere exactly
    case Geometry::kSheet:
      // A square cloth over a round table (radius 0.6, rounded edge 0.15): flat on top, bent
      // over the edge, hanging in folds that widen towards the hem and lowest at the corners.
      // The parameters are the cloth's own flat coordinates, so the texture lies undistorted on
      // the table top.
      model.patches = ParametricPatches(
          [](double x, double y) {
            constexpr double kTable = 0.6, kEdge = 0.15, kFold = 0.16;
            const double rho = std::hypot(x, y), theta = std::atan2(y, x);
            const double hang = std::max(rho - kTable, 0.0);
            double r = rho, z = 0;
            if (hang <= 0) {
              // on the table top
            } else if (hang < kEdge * kPi / 2) {
              r = kTable + kEdge * std::sin(hang / kEdge);
              z = -kEdge * (1 - std::cos(hang / kEdge));
            } else {
              r = kTable + kEdge;
              z = -kEdge - (hang - kEdge * kPi / 2);
            }
            const double fall = hang / (std::sqrt(2.0) - kTable);
            r += kFold * fall * std::sin(8 * theta);
            return glm::dvec3(r * std::cos(theta), r * std::sin(theta), z);
          },
          -1, 1, 8, -1, 1, 8);
      break;
    case Geometry::kCylinder:  // a sleeve: radius 0.6, height 1.6 (corners on the unit sphere)
      model.patches = ParametricPatches(
          [](double a, double z) { return glm::dvec3(0.6 * std::cos(a), 0.6 * std::sin(a), z); },
          0, 2 * kPi, 8, -0.8, 0.8, 1);
      return model;
    case Geometry::kSphere:
      model.patches = ParametricPatches(
          [](double a, double b) {
            return glm::dvec3(std::cos(b) * std::cos(a), std::cos(b) * std::sin(a), std::sin(b));
          },
          0, 2 * kPi, 8, -kPi / 2, kPi / 2, 4);
      model.closed = true;
      return model;
    case Geometry::kTorus:  // a cushion ring: R 0.7, r 0.3 (outer radius 1)
      model.patches = ParametricPatches(
          [](double a, double b) {
            const double ring = 0.7 + 0.3 * std::cos(b);
            return glm::dvec3(ring * std::cos(a), ring * std::sin(a), 0.3 * std::sin(b));
          },
          0, 2 * kPi, 8, -kPi, kPi, 8);
      model.closed = true;
      return model;
    case Geometry::kTeapot:
      // Not closed: the spout is open at its tip and the lid leaves a gap inside the rim.
      model.patches = TeapotPatches();
      break;
  }
  FitUnitSphere(&model.patches);
  return model;
}

}  // namespace textile::render
