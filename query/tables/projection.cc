#include "query/tables/projection.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "query/tables/vector_math.h"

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

// f of one vector given as contiguous pieces (TableLayout::ForEachLowerBoundPiece): U x and
// ||x||^2 summed piece by piece in double, then written as floats.
class Mapper {
 public:
  explicit Mapper(const TableProjection& p) : p_(p), y_(p.axes) {}
  void Start() {
    std::fill(y_.begin(), y_.end(), 0.0);
    norm_sq_ = 0;
  }
  void Add(int offset, const float* x, int size) {
    for (int i = 0; i < p_.axes; ++i)
      y_[i] += DotDouble(p_.matrix.data() + size_t(i) * p_.lb_dims + offset, x, size);
    for (int j = 0; j < size; ++j) norm_sq_ += double(x[j]) * x[j];
  }
  void Write(float* out) const {
    double along = 0;
    for (int i = 0; i < p_.axes; ++i) {
      out[i] = float(y_[i] * kContraction);
      along += y_[i] * y_[i];
    }
    // With orthonormal U in double, ||x_perp||^2 = ||x||^2 - ||U x||^2 up to ~1e-15 ||x||^2.
    if (p_.dims > p_.axes) out[p_.axes] = float(std::sqrt(std::max(0.0, norm_sq_ - along)));
  }

 private:
  const TableProjection& p_;
  std::vector<double> y_;
  double norm_sq_ = 0;
};

}  // namespace

void TableProjection::Apply(const float* lb, float* out) const {
  Mapper mapper(*this);
  mapper.Start();
  mapper.Add(0, lb, lb_dims);
  mapper.Write(out);
}

TableProjection ComputeProjection(const FeatureTable& table, int dims, int train_rows) {
  TableProjection p;
  p.lb_dims = table.layout().lb_dims();
  const int n = int(table.rows());
  p.axes = std::min(dims, p.lb_dims);
  if (p.axes <= 0 || n == 0) {
    p.axes = 0;
    return p;
  }
  const int d = p.lb_dims, k = p.axes;
  p.dims = k < d ? k + 1 : k;
  std::vector<double> axes(size_t(d) * k, 0.0);  // column-major d x k
  if (k == d || n < 2 * k) {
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
  p.matrix = std::move(axes);  // column-major d x k is row-major k x d

  p.rows.resize(size_t(n) * p.dims);
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    Mapper mapper(p);
    for (int r = range.start; r < range.end; ++r) {
      mapper.Start();
      table.ForEachLowerBoundPiece(uint32_t(r), [&](int offset, const float* x, int size) {
        mapper.Add(offset, x, size);
      });
      mapper.Write(p.rows.data() + size_t(r) * p.dims);
    }
  });
  return p;
}

}  // namespace textile::query
