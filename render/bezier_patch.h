#pragma once

#include <array>
#include <functional>

#include <glm/vec3.hpp>

namespace textile::render {

// A point of a patch with its analytic frame (docs/design.md, "Rendering"): tangent dp/du,
// bitangent dp/dv and the unit normal du x dv.
struct SurfacePoint {
  glm::dvec3 position;
  glm::dvec3 du;
  glm::dvec3 dv;
  glm::dvec3 normal;
};

// A bicubic Bezier patch p(u, v) = sum_i sum_j B_i(u) B_j(v) C_ij on [0, 1]^2.
class BezierPatch {
 public:
  // control[4 * j + i] is C_ij: i along u, j along v.
  explicit BezierPatch(const std::array<glm::dvec3, 16>& control) : control_(control) {}

  // The bicubic that interpolates f and its first and mixed derivatives at the corners of
  // [u0, u1] x [v0, v1] (bicubic Hermite data converted to Bezier form; derivatives by central
  // differences), re-parameterised to [0, 1]^2. Adjacent patches of one smooth f share their
  // boundary curves and tangents, so the surface is C1 across patches.
  static BezierPatch Fit(const std::function<glm::dvec3(double, double)>& f, double u0, double u1,
                         double v0, double v1);

  const glm::dvec3& control(int i, int j) const { return control_[4 * j + i]; }
  glm::dvec3& control(int i, int j) { return control_[4 * j + i]; }

  // Position and frame at (u, v). Where du x dv vanishes (a pole where a row of control points
  // collapses, as on the teapot's lid and bottom) the frame is taken a little way into the patch,
  // so every point has a usable normal and tangents.
  SurfacePoint Evaluate(double u, double v) const;
  glm::dvec3 Position(double u, double v) const;

  // The largest |p_uu|, |p_uv|, |p_vv| over the patch. They are polynomials of degree <= 3 in
  // each parameter, so their maxima over a 9 x 9 grid are within a few percent of the true ones
  // (the control net's differences bound them too, but up to twice too high on a sphere).
  struct Curvature {
    double uu = 0, uv = 0, vv = 0;
  };
  Curvature MaxSecondDerivatives() const;

  // The same patch with (u, v) reversed in both directions (normal unchanged) or in u only
  // (normal flipped).
  BezierPatch Reversed(bool reverse_u, bool reverse_v) const;

 private:
  void Derivatives(double u, double v, glm::dvec3* p, glm::dvec3* du, glm::dvec3* dv) const;
  std::array<glm::dvec3, 16> control_;
};

}  // namespace textile::render
