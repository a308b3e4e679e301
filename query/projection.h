#pragma once

#include <vector>

#include "query/feature_table.h"
#include "query/huge_page_allocator.h"

namespace textile::query {

// A contractive linear map of one table's lower-bound space: the first principal axes of its
// rows (orthonormal rows, scaled by 1 - 1e-6 so rounding cannot make it expand), so that
// ||P x - P y|| <= ||x - y||; and every row of the table mapped (rows x dims, table row order).
struct TableProjection {
  int dims = 0;
  int lb_dims = 0;
  std::vector<float> matrix;  // dims x lb_dims
  HugeVector<float> rows;     // table rows x dims

  void Apply(const float* lb, float* out) const;
};

// Principal axes from up to train_rows rows (strided), by subspace iteration on their
// covariance; the identity when the space has no more than `dims` dimensions.
TableProjection ComputeProjection(const FeatureTable& table, int dims, int train_rows);

}  // namespace textile::query
