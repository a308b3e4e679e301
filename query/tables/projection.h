#pragma once

#include <vector>

#include "query/tables/feature_table.h"
#include "query/tables/huge_page_allocator.h"

namespace textile::query {

// A contractive map of one table's lower-bound space, f(x) = (s U x, ||x - U^T U x||): the
// first principal axes U of its rows (orthonormal rows, scaled by s = 1 - 1e-6 so rounding
// cannot make it expand), then the norm of what the axes leave out (the residual), so that
// ||f(x) - f(y)||^2 = s^2 ||U (x - y)||^2 + (||x_perp|| - ||y_perp||)^2 <= ||x - y||^2 (the
// residuals' norms differ by at most the norm of their difference, the triangle inequality);
// and every row of the table mapped (rows x dims, table row order). The residual costs one
// float a row and bounds the energy outside the axes, which the axes alone leave unbounded.
// Without a residual when the axes span the space. U and the residual are computed in double
// (r^2 = ||x||^2 - ||U x||^2 would lose r in float when the axes hold most of the energy).
struct TableProjection {
  int dims = 0;     // values of f: the axes, then the residual when axes < lb_dims
  int axes = 0;
  int lb_dims = 0;
  std::vector<double> matrix;  // axes x lb_dims, U (orthonormal rows, unscaled)
  HugeVector<float> rows;      // table rows x dims

  // f of a lower-bound vector (lb_dims values) into out (dims values).
  void Apply(const float* lb, float* out) const;
};

// Principal axes from up to train_rows rows (strided), by subspace iteration on their
// covariance; the identity when the space has no more than `dims` dimensions.
TableProjection ComputeProjection(const FeatureTable& table, int dims, int train_rows);

}  // namespace textile::query
