#include "render/bezier_patch.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace textile::render {
namespace {

void Bernstein(double t, double b[4], double d[4]) {
  const double s = 1 - t;
  b[0] = s * s * s;
  b[1] = 3 * t * s * s;
  b[2] = 3 * t * t * s;
  b[3] = t * t * t;
  d[0] = -3 * s * s;
  d[1] = 3 * s * s - 6 * t * s;
  d[2] = 6 * t * s - 3 * t * t;
  d[3] = 3 * t * t;
}

void SecondBernstein(double t, double d2[4]) {
  d2[0] = 6 * (1 - t);
  d2[1] = 18 * t - 12;
  d2[2] = 6 - 18 * t;
  d2[3] = 6 * t;
}

}  // namespace

BezierPatch BezierPatch::Fit(const std::function<glm::dvec3(double, double)>& f, double u0,
                             double u1, double v0, double v1) {
  const double su = u1 - u0, sv = v1 - v0;
  const double hu = 1e-4 * su, hv = 1e-4 * sv;
  std::array<glm::dvec3, 16> c;
  for (int cj = 0; cj < 2; ++cj) {
    for (int ci = 0; ci < 2; ++ci) {
      const double u = ci ? u1 : u0, v = cj ? v1 : v0;
      const glm::dvec3 p = f(u, v);
      // Derivatives with respect to the patch's own [0, 1] parameters.
      const glm::dvec3 pu = (f(u + hu, v) - f(u - hu, v)) / (2 * hu) * su;
      const glm::dvec3 pv = (f(u, v + hv) - f(u, v - hv)) / (2 * hv) * sv;
      const glm::dvec3 puv = (f(u + hu, v + hv) - f(u + hu, v - hv) - f(u - hu, v + hv) +
                              f(u - hu, v - hv)) / (4 * hu * hv) * (su * sv);
      // Hermite corner data to Bezier: the inner control points sit a third of the derivative
      // away from the corner, towards the patch.
      const double du = ci ? -1.0 : 1.0, dv = cj ? -1.0 : 1.0;
      const int i0 = ci ? 3 : 0, j0 = cj ? 3 : 0;
      const int i1 = ci ? 2 : 1, j1 = cj ? 2 : 1;
      c[4 * j0 + i0] = p;
      c[4 * j0 + i1] = p + du * pu / 3.0;
      c[4 * j1 + i0] = p + dv * pv / 3.0;
      c[4 * j1 + i1] = p + du * pu / 3.0 + dv * pv / 3.0 + du * dv * puv / 9.0;
    }
  }
  return BezierPatch(c);
}

void BezierPatch::Derivatives(double u, double v, glm::dvec3* p, glm::dvec3* du,
                              glm::dvec3* dv) const {
  double bu[4], du_b[4], bv[4], dv_b[4];
  Bernstein(u, bu, du_b);
  Bernstein(v, bv, dv_b);
  *p = *du = *dv = glm::dvec3(0);
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) {
      const glm::dvec3& c = control_[4 * j + i];
      *p += bu[i] * bv[j] * c;
      *du += du_b[i] * bv[j] * c;
      *dv += bu[i] * dv_b[j] * c;
    }
  }
}

glm::dvec3 BezierPatch::Position(double u, double v) const {
  glm::dvec3 p, du, dv;
  Derivatives(u, v, &p, &du, &dv);
  return p;
}

SurfacePoint BezierPatch::Evaluate(double u, double v) const {
  SurfacePoint s;
  Derivatives(u, v, &s.position, &s.du, &s.dv);
  glm::dvec3 n = glm::cross(s.du, s.dv);
  const double scale = std::max(glm::dot(s.du, s.du) + glm::dot(s.dv, s.dv), 1e-30);
  if (glm::dot(n, n) < 1e-12 * scale * scale || glm::dot(s.du, s.du) < 1e-12 * scale ||
      glm::dot(s.dv, s.dv) < 1e-12 * scale) {
    // Degenerate: borrow the frame of a point just inside the patch.
    constexpr double kStep = 1e-3;
    const double u2 = u < 0.5 ? u + kStep : u - kStep, v2 = v < 0.5 ? v + kStep : v - kStep;
    glm::dvec3 p2;
    Derivatives(u2, v2, &p2, &s.du, &s.dv);
    n = glm::cross(s.du, s.dv);
  }
  s.normal = glm::normalize(n);
  return s;
}

BezierPatch::Curvature BezierPatch::MaxSecondDerivatives() const {
  Curvature m;
  for (int b = 0; b <= 8; ++b) {
    for (int a = 0; a <= 8; ++a) {
      const double u = a / 8.0, v = b / 8.0;
      double bu[4], du[4], d2u[4], bv[4], dv[4], d2v[4];
      Bernstein(u, bu, du);
      Bernstein(v, bv, dv);
      SecondBernstein(u, d2u);
      SecondBernstein(v, d2v);
      glm::dvec3 uu(0), uv(0), vv(0);
      for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 4; ++i) {
          const glm::dvec3& c = control_[4 * j + i];
          uu += d2u[i] * bv[j] * c;
          uv += du[i] * dv[j] * c;
          vv += bu[i] * d2v[j] * c;
        }
      }
      m.uu = std::max(m.uu, glm::length(uu));
      m.uv = std::max(m.uv, glm::length(uv));
      m.vv = std::max(m.vv, glm::length(vv));
    }
  }
  return m;
}

BezierPatch BezierPatch::Reversed(bool reverse_u, bool reverse_v) const {
  std::array<glm::dvec3, 16> c;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      c[4 * j + i] = control(reverse_u ? 3 - i : i, reverse_v ? 3 - j : j);
  return BezierPatch(c);
}

}  // namespace textile::render
