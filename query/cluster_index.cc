#include "query/cluster_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "query/segment.h"

namespace textile::query {
namespace {

// Shrinks the projection a little below norm 1 so rounding cannot make it expand.
constexpr double kContraction = 1.0 - 1e-6;

float SquaredL2(const float* a, const float* b, int n) {
  float sum = 0;
  for (int i = 0; i < n; ++i) {
    const float d = a[i] - b[i];
    sum += d * d;
  }
  return sum;
}

// Rows of `m` (dims x cols) made orthonormal in double (modified Gram-Schmidt), then scaled by
// kContraction: ||P x|| <= ||x|| for every x.
std::vector<float> Orthonormalise(const cv::Mat& m) {
  const int rows = m.rows, cols = m.cols;
  std::vector<std::vector<double>> q(rows, std::vector<double>(cols));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) q[r][c] = m.at<float>(r, c);
    for (int p = 0; p < r; ++p) {
      double dot = 0;
      for (int c = 0; c < cols; ++c) dot += q[r][c] * q[p][c];
      for (int c = 0; c < cols; ++c) q[r][c] -= dot * q[p][c];
    }
    double norm = 0;
    for (int c = 0; c < cols; ++c) norm += q[r][c] * q[r][c];
    norm = std::sqrt(norm);
    if (!(norm > 1e-12)) throw std::runtime_error("degenerate PCA axis");
    for (int c = 0; c < cols; ++c) q[r][c] /= norm;
  }
  std::vector<float> out(size_t(rows) * cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) out[size_t(r) * cols + c] = float(q[r][c] * kContraction);
  return out;
}

void MatVec(const std::vector<float>& matrix, int rows, int cols, const float* x, float* out) {
  for (int r = 0; r < rows; ++r) {
    const float* m = matrix.data() + size_t(r) * cols;
    double sum = 0;
    for (int c = 0; c < cols; ++c) sum += double(m[c]) * x[c];
    out[r] = float(sum);
  }
}

// Nearest of `centers` (rows of a CV_32F matrix) for every row of `points`, through a coarse
// level of about sqrt(k) groups of centers (the point's two nearest groups are searched): the
// clusters only need to be tight, not the exact Voronoi cells.
std::vector<int> Assign(const cv::Mat& points, const cv::Mat& centers, uint64_t seed) {
  const int k = centers.rows, dims = centers.cols;
  std::vector<int> labels(points.rows, 0);
  if (k == 1) return labels;
  const int groups = k <= 64 ? 1 : int(std::round(std::sqrt(double(k))));
  std::vector<int> group_of(k, 0);
  cv::Mat group_centers;
  if (groups > 1) {
    cv::Mat group_labels;
    cv::theRNG().state = seed ^ 0x9e3779b97f4a7c15ull;
    cv::kmeans(centers, groups, group_labels,
               cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 20, 1e-4), 1,
               cv::KMEANS_PP_CENTERS, group_centers);
    for (int i = 0; i < k; ++i) group_of[i] = group_labels.at<int>(i);
  }
  std::vector<std::vector<int>> members(groups);
  for (int i = 0; i < k; ++i) members[group_of[i]].push_back(i);
  cv::parallel_for_(cv::Range(0, points.rows), [&](const cv::Range& range) {
    for (int p = range.start; p < range.end; ++p) {
      const float* x = points.ptr<float>(p);
      int g1 = 0, g2 = -1;
      if (groups > 1) {
        float d1 = std::numeric_limits<float>::max(), d2 = d1;
        for (int g = 0; g < groups; ++g) {
          const float d = SquaredL2(x, group_centers.ptr<float>(g), dims);
          if (d < d1) {
            d2 = d1, g2 = g1;
            d1 = d, g1 = g;
          } else if (d < d2) {
            d2 = d, g2 = g;
          }
        }
      }
      float best = std::numeric_limits<float>::max();
      int label = 0;
      for (int g : {g1, g2}) {
        if (g < 0) continue;
        for (int c : members[g]) {
          const float d = SquaredL2(x, centers.ptr<float>(c), dims);
          if (d < best) best = d, label = c;
        }
      }
      labels[p] = label;
    }
  });
  return labels;
}

}  // namespace

std::unique_ptr<ClusterIndex> ClusterIndex::Build(const Segment& segment,
                                                  std::vector<IndexTerm> terms,
                                                  const ClusterIndexOptions& options) {
  std::unique_ptr<ClusterIndex> index(new ClusterIndex());
  const int num_terms = int(terms.size());
  std::vector<const FeatureTable*> tables;
  for (const IndexTerm& term : terms) {
    const FeatureTable* table = segment.table(term.key);
    if (table == nullptr) throw std::invalid_argument("index over absent table " + term.key.ToString());
    tables.push_back(table);
  }
  index->terms_ = std::move(terms);

  // Members: samples with every table; their row in each.
  std::vector<uint32_t> members;
  std::vector<std::vector<int32_t>> rows(num_terms);
  for (uint32_t slot = 0; slot < segment.size(); ++slot) {
    bool all = true;
    for (int t = 0; t < num_terms && all; ++t) all = segment.row(index->terms_[t].key, slot) >= 0;
    if (!all) continue;
    members.push_back(slot);
    for (int t = 0; t < num_terms; ++t) rows[t].push_back(segment.row(index->terms_[t].key, slot));
  }
  const int n = int(members.size());
  const int train = std::min(n, std::max(1, options.train_rows));
  const int train_stride = std::max(1, n / std::max(1, train));

  // Per table: the projection (PCA on a strided subset), then every member projected.
  index->data_.resize(num_terms);
  int feature_dims = 0;
  for (int t = 0; t < num_terms; ++t) {
    TermData& d = index->data_[t];
    const FeatureTable& table = *tables[t];
    d.lb_dims = table.layout().lb_dims();
    d.dims = std::min(options.projection_dims, d.lb_dims);
    if (n > 0 && d.dims > 0) {
      cv::Mat axes;
      if (d.dims == d.lb_dims || n < 2 * d.dims) {
        d.dims = std::min(d.dims, d.lb_dims);
        axes = cv::Mat::eye(d.dims, d.lb_dims, CV_32F);
      } else {
        const int samples = (n + train_stride - 1) / train_stride;
        cv::Mat data(samples, d.lb_dims, CV_32F);
        for (int i = 0; i < samples; ++i)
          table.LowerBoundVector(rows[t][size_t(i) * train_stride],
                                 {data.ptr<float>(i), size_t(d.lb_dims)});
        cv::PCA pca(data, cv::noArray(), cv::PCA::DATA_AS_ROW, d.dims);
        axes = pca.eigenvectors;
        d.dims = axes.rows;
      }
      d.matrix = Orthonormalise(axes);
    }
    feature_dims += d.dims;
  }

  // Clustering features: the tables' projections side by side, weighted by their coefficients.
  cv::Mat features(n, std::max(1, feature_dims), CV_32F, cv::Scalar(0));
  std::vector<std::vector<float>> projected(num_terms);
  for (int t = 0; t < num_terms; ++t) projected[t].resize(size_t(n) * index->data_[t].dims);
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    std::vector<float> lb;
    for (int i = range.start; i < range.end; ++i) {
      int column = 0;
      for (int t = 0; t < num_terms; ++t) {
        const TermData& d = index->data_[t];
        lb.resize(d.lb_dims);
        tables[t]->LowerBoundVector(rows[t][i], lb);
        float* out = projected[t].data() + size_t(i) * d.dims;
        MatVec(d.matrix, d.dims, d.lb_dims, lb.data(), out);
        const float w = float(index->terms_[t].coefficient);
        for (int j = 0; j < d.dims; ++j) features.at<float>(i, column + j) = w * out[j];
        column += d.dims;
      }
    }
  });

  int k = options.clusters > 0 ? options.clusters : int(std::round(std::sqrt(double(n))));
  k = std::clamp(k, 1, std::max(1, n));
  std::vector<int> labels(n, 0);
  if (k > 1) {
    const int kmeans_rows = std::min(n, std::max(16 * k, train));
    const int stride = std::max(1, n / kmeans_rows);
    cv::Mat subset;
    for (int i = 0; i < n && subset.rows < kmeans_rows; i += stride) subset.push_back(features.row(i));
    cv::Mat subset_labels, centers;
    cv::theRNG().state = options.seed;
    cv::kmeans(subset, std::min(k, subset.rows), subset_labels,
               cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS,
                                options.kmeans_iterations, 1e-4),
               1, cv::KMEANS_PP_CENTERS, centers);
    labels = Assign(features, centers, options.seed);
    k = centers.rows;
  }
  features.release();

  // Counting sort by cluster; empty clusters dropped.
  std::vector<uint32_t> count(k, 0);
  for (int label : labels) ++count[label];
  std::vector<int> renumber(k, -1);
  int clusters = 0;
  for (int c = 0; c < k; ++c)
    if (count[c] > 0) renumber[c] = clusters++;
  index->cluster_begin_.assign(clusters + 1, 0);
  for (int c = 0; c < k; ++c)
    if (renumber[c] >= 0) index->cluster_begin_[renumber[c] + 1] = count[c];
  for (int c = 0; c < clusters; ++c) index->cluster_begin_[c + 1] += index->cluster_begin_[c];
  std::vector<uint32_t> position(n), next(index->cluster_begin_.begin(), index->cluster_begin_.end() - 1);
  for (int i = 0; i < n; ++i) position[i] = next[renumber[labels[i]]]++;
  index->slots_.resize(n);
  std::vector<std::vector<int32_t>> rows_at(num_terms, std::vector<int32_t>(n));
  for (int i = 0; i < n; ++i) {
    index->slots_[position[i]] = members[i];
    for (int t = 0; t < num_terms; ++t) rows_at[t][position[i]] = rows[t][i];
  }
  for (int t = 0; t < num_terms; ++t) {
    TermData& d = index->data_[t];
    d.projected.resize(projected[t].size());
    for (int i = 0; i < n; ++i)
      std::copy_n(projected[t].data() + size_t(i) * d.dims, d.dims,
                  d.projected.data() + size_t(position[i]) * d.dims);
    projected[t] = {};
  }

  // Centroids and radii in each table's full lower-bound space.
  for (int t = 0; t < num_terms; ++t) {
    TermData& d = index->data_[t];
    d.centroids.assign(size_t(clusters) * d.lb_dims, 0.f);
    d.radii.assign(clusters, 0.0);
    cv::parallel_for_(cv::Range(0, clusters), [&](const cv::Range& range) {
      std::vector<float> lb(d.lb_dims);
      std::vector<double> sum(d.lb_dims);
      for (int c = range.start; c < range.end; ++c) {
        const uint32_t b = index->cluster_begin_[c], e = index->cluster_begin_[c + 1];
        std::fill(sum.begin(), sum.end(), 0.0);
        for (uint32_t p = b; p < e; ++p) {
          tables[t]->LowerBoundVector(rows_at[t][p], lb);
          for (int j = 0; j < d.lb_dims; ++j) sum[j] += lb[j];
        }
        float* centroid = d.centroids.data() + size_t(c) * d.lb_dims;
        for (int j = 0; j < d.lb_dims; ++j) centroid[j] = float(sum[j] / (e - b));
        double radius = 0;
        for (uint32_t p = b; p < e; ++p) {
          tables[t]->LowerBoundVector(rows_at[t][p], lb);
          double r = 0;
          for (int j = 0; j < d.lb_dims; ++j) {
            const double diff = double(lb[j]) - centroid[j];
            r += diff * diff;
          }
          radius = std::max(radius, std::sqrt(r));
        }
        d.radii[c] = radius;
      }
    });
  }
  return index;
}

void ClusterIndex::Project(int term, std::span<const float> lb, std::span<float> out) const {
  const TermData& d = data_[term];
  MatVec(d.matrix, d.dims, d.lb_dims, lb.data(), out.data());
}

double ClusterIndex::ClusterBound(int term, int cluster, std::span<const float> query_lb) const {
  const TermData& d = data_[term];
  const float* c = d.centroids.data() + size_t(cluster) * d.lb_dims;
  double sum = 0;
  for (int j = 0; j < d.lb_dims; ++j) {
    const double diff = double(query_lb[j]) - c[j];
    sum += diff * diff;
  }
  return std::max(0.0, std::sqrt(sum) - d.radii[cluster]);
}

size_t ClusterIndex::MemoryBytes() const {
  size_t bytes = cluster_begin_.capacity() * 4 + slots_.capacity() * 4;
  for (const TermData& d : data_)
    bytes += (d.matrix.capacity() + d.projected.capacity() + d.centroids.capacity()) * 4 +
             d.radii.capacity() * 8;
  return bytes;
}

}  // namespace textile::query
