#include "query/projection.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "query/vector_math.h"

namespace textile::query {
namespace {

constexpr double kContraction = 1.0 - 1e-6;

// Modified Gram-Schmidt on the columns of v (d x k, column-major); a column that vanishes is
// replaced by a fresh random direction.
void Orthonormalise(std::vector<double>& v, int d, int k, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  for (int c = 0; c < k; ++c) {
    double* col = v.data() + size_t(c) * d;
    for (int attempt = 0; attempt < 3; ++attempt) {
      for (int p = 0; p < c; ++p) {
        const double* prev = v.data() + size_t(p) * d;
        double dot = 0;
        for (int i = 0; i < d; ++i) dot += col[i] * prev[i];
        for (int i = 0; i < d; ++i) col[i] -= dot * prev[i];
      }
      double norm = 0;
      for (int i = 0; i < d; ++i) norm += col[i] * col[i];
      norm = std::sqrt(norm);
      if (norm > 1e-9) {
        for (int i = 0; i < d; ++i) col[i] /= norm;
        break;
      }
      for (int i = 0; i < d; ++i) col[i] = normal(rng);
    }
  }
}

}  // namespace

void TableProjection::Apply(const float* lb, float* out) const {
  for (int r = 0; r < dims; ++r) out[r] = Dot(matrix.data() + size_t(r) * lb_dims, lb, lb_dims);
}

TableProjection ComputeProjection(const FeatureTable& table, int dims, int train_rows) {
  TableProjection p;
  p.lb_dims = table.layout().lb_dims();
  const int n = int(table.rows());
  p.dims = std::min(dims, p.lb_dims);
  if (p.dims <= 0 || n == 0) {
    p.dims = 0;
    return p;
  }
  const int d = p.lb_dims, k = p.dims;
  std::vector<double> axes(size_t(d) * k, 0.0);  // column-major d x k
  if (k == d || n < 2 * k) {
    p.dims = k;
    for (int c = 0; c < k; ++c) axes[size_t(c) * d + c] = 1;
  } else {
    // Centred training rows, transposed (d x m) so each covariance entry is one dot product.
    const int stride = std::max(1, n / std::max(1, train_rows));
    const int m = (n + stride - 1) / stride;
    std::vector<float> x(size_t(d) * m);
    std::vector<float> lb(d);
    std::vector<double> mean(d, 0.0);
    for (int j = 0; j < m; ++j) {
      table.LowerBoundVector(uint32_t(j) * stride, lb);
      for (int i = 0; i < d; ++i) {
        x[size_t(i) * m + j] = lb[i];
        mean[i] += lb[i];
      }
    }
    for (int i = 0; i < d; ++i) {
      mean[i] /= m;
      for (int j = 0; j < m; ++j) x[size_t(i) * m + j] -= float(mean[i]);
    }
    std::vector<double> cov(size_t(d) * d);
    cv::parallel_for_(cv::Range(0, d), [&](const cv::Range& range) {
      for (int a = range.start; a < range.end; ++a) {
        const float* xa = x.data() + size_t(a) * m;
        for (int b = a; b < d; ++b) {
          const float* xb = x.data() + size_t(b) * m;
          float sum = 0;
          for (int j = 0; j < m; ++j) sum += xa[j] * xb[j];
          cov[size_t(a) * d + b] = cov[size_t(b) * d + a] = double(sum) / m;
        }
      }
    });
    // Subspace iteration: V <- orth(C V).
    std::mt19937_64 rng(12345);
    std::normal_distribution<double> normal;
    for (double& v : axes) v = normal(rng);
    Orthonormalise(axes, d, k, rng);
    std::vector<double> next(axes.size());
    for (int iteration = 0; iteration < 40; ++iteration) {
      cv::parallel_for_(cv::Range(0, k), [&](const cv::Range& range) {
        for (int c = range.start; c < range.end; ++c) {
          const double* v = axes.data() + size_t(c) * d;
          double* out = next.data() + size_t(c) * d;
          for (int i = 0; i < d; ++i) {
            const double* row = cov.data() + size_t(i) * d;
            double sum = 0;
            for (int j = 0; j < d; ++j) sum += row[j] * v[j];
            out[i] = sum;
          }
        }
      });
      axes.swap(next);
      Orthonormalise(axes, d, k, rng);
    }
  }
  p.matrix.resize(size_t(k) * d);
  for (int r = 0; r < k; ++r)
    for (int c = 0; c < d; ++c)
      p.matrix[size_t(r) * d + c] = float(axes[size_t(r) * d + c] * kContraction);

  p.rows.resize(size_t(n) * k);
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    for (int r = range.start; r < range.end; ++r) {
      float* out = p.rows.data() + size_t(r) * k;
      std::fill(out, out + k, 0.f);
      table.ForEachLowerBoundPiece(uint32_t(r), [&](int offset, const float* x, int size) {
        for (int i = 0; i < k; ++i) out[i] += Dot(p.matrix.data() + size_t(i) * d + offset, x, size);
      });
    }
  });
  return p;
}

}  // namespace textile::query
