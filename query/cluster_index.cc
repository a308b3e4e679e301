#include "query/cluster_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "query/segment.h"
#include "query/vector_math.h"

namespace textile::query {
namespace {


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

// Orders the rows [first, last) (indices into features' rows) as the leaves of a k-d tree: split
// at the median of the widest feature, until at most max_rows are left; appends the leaves' sizes.
void SplitIntoBlocks(const cv::Mat& features, int* first, int* last, int max_rows,
                     std::vector<uint32_t>* sizes) {
  const int count = int(last - first);
  if (count <= max_rows) {
    sizes->push_back(uint32_t(count));
    return;
  }
  int widest = 0;
  float widest_span = -1;
  for (int j = 0; j < features.cols; ++j) {
    float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
    for (const int* p = first; p < last; ++p) {
      const float v = features.ptr<float>(*p)[j];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (hi - lo > widest_span) widest_span = hi - lo, widest = j;
  }
  int* mid = first + count / 2;
  std::nth_element(first, mid, last, [&](int a, int b) {
    return features.ptr<float>(a)[widest] < features.ptr<float>(b)[widest];
  });
  SplitIntoBlocks(features, first, mid, max_rows, sizes);
  SplitIntoBlocks(features, mid, last, max_rows, sizes);
}

}  // namespace

std::unique_ptr<ClusterIndex> ClusterIndex::Build(
    const Segment& segment, std::vector<IndexTerm> terms, const ClusterIndexOptions& options,
    const std::map<TableKey, TableProjection>& projections) {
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

  // Each table's projection (shared by the segment's indexes), its rows copied in member order;
  // the clustering features are the projections side by side, weighted by the coefficients.
  index->data_.resize(num_terms);
  int feature_dims = 0;
  std::vector<const TableProjection*> maps(num_terms);
  for (int t = 0; t < num_terms; ++t) {
    maps[t] = &projections.at(index->terms_[t].key);
    TermData& d = index->data_[t];
    d.lb_dims = tables[t]->layout().lb_dims();
    d.dims = maps[t]->dims;
    d.map.dims = maps[t]->dims;
    d.map.axes = maps[t]->axes;
    d.map.lb_dims = maps[t]->lb_dims;
    d.map.matrix = maps[t]->matrix;
    feature_dims += d.dims;
  }
  // Columns: every table's axes, then every table's residual. k-means sees the axes only (the
  // first axis_dims columns): a residual norm is no direction, and clustering on it (a large
  // value where the axes leave much energy out, as combined's) makes shells whose balls are
  // wide; the blocks split on every column, as their boxes bound all of them.
  int axis_dims = 0;
  for (int t = 0; t < num_terms; ++t) axis_dims += maps[t]->axes;
  cv::Mat features(n, std::max(1, feature_dims), CV_32F, cv::Scalar(0));
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      float* f = features.ptr<float>(i);
      float* residual = f + axis_dims;
      for (int t = 0; t < num_terms; ++t) {
        const float* p = maps[t]->rows.data() + size_t(rows[t][i]) * maps[t]->dims;
        const float w = float(index->terms_[t].coefficient);
        for (int j = 0; j < maps[t]->axes; ++j) *f++ = w * p[j];
        for (int j = maps[t]->axes; j < maps[t]->dims; ++j) *residual++ = w * p[j];
      }
    }
  });
  cv::Mat axis_features = features.colRange(0, std::max(1, axis_dims));

  int k = options.clusters > 0 ? options.clusters : int(std::round(std::sqrt(double(n))));
  k = std::clamp(k, 1, std::max(1, n));
  std::vector<int> labels(n, 0);
  if (k > 1) {
    const int kmeans_rows = std::min(n, std::max(8 * k, train));
    const int stride = std::max(1, n / kmeans_rows);
    cv::Mat subset;
    for (int i = 0; i < n && subset.rows < kmeans_rows; i += stride)
      subset.push_back(axis_features.row(i));
    cv::Mat subset_labels, centers;
    cv::theRNG().state = options.seed;
    cv::kmeans(subset, std::min(k, subset.rows), subset_labels,
               cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS,
                                options.kmeans_iterations, 1e-4),
               1, cv::KMEANS_PP_CENTERS, centers);
    labels = Assign(axis_features, centers, options.seed);
    k = centers.rows;
  }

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
  // Each cluster's rows reordered into blocks (k-d leaves over the clustering features).
  {
    std::vector<int> member_at(n);
    for (int i = 0; i < n; ++i) member_at[position[i]] = i;
    std::vector<std::vector<uint32_t>> block_sizes(clusters);
    const int block_rows = std::max(1, options.block_rows);
    cv::parallel_for_(cv::Range(0, clusters), [&](const cv::Range& range) {
      for (int c = range.start; c < range.end; ++c)
        SplitIntoBlocks(features, member_at.data() + index->cluster_begin_[c],
                        member_at.data() + index->cluster_begin_[c + 1], block_rows,
                        &block_sizes[c]);
    });
    for (int p = 0; p < n; ++p) position[member_at[p]] = uint32_t(p);
    index->cluster_block_.assign(1, 0);
    index->block_begin_.assign(1, 0);
    for (int c = 0; c < clusters; ++c) {
      for (uint32_t size : block_sizes[c]) index->block_begin_.push_back(index->block_begin_.back() + size);
      index->cluster_block_.push_back(uint32_t(index->block_begin_.size() - 1));
    }
  }
  axis_features.release();
  features.release();
  index->slots_.resize(n);
  std::vector<std::vector<int32_t>> rows_at(num_terms, std::vector<int32_t>(n));
  for (int i = 0; i < n; ++i) {
    index->slots_[position[i]] = members[i];
    for (int t = 0; t < num_terms; ++t) rows_at[t][position[i]] = rows[t][i];
  }
  for (int t = 0; t < num_terms; ++t) {
    TermData& d = index->data_[t];
    d.projected.resize(size_t(n) * d.dims);
    for (int i = 0; i < n; ++i)
      std::copy_n(maps[t]->rows.data() + size_t(rows[t][i]) * d.dims, d.dims,
                  d.projected.data() + size_t(position[i]) * d.dims);
  }

  // Boxes of the blocks and of the clusters in each table's P space.
  for (int t = 0; t < num_terms; ++t) {
    TermData& d = index->data_[t];
    const int dims = d.dims;
    const uint32_t blocks = uint32_t(index->block_begin_.size() - 1);
    d.block_box.resize(size_t(blocks) * 2 * dims);
    d.cluster_box.resize(size_t(clusters) * 2 * dims);
    cv::parallel_for_(cv::Range(0, clusters), [&](const cv::Range& range) {
      for (int c = range.start; c < range.end; ++c) {
        float* clo = d.cluster_box.data() + size_t(c) * 2 * dims;
        float* chi = clo + dims;
        std::fill(clo, clo + dims, std::numeric_limits<float>::max());
        std::fill(chi, chi + dims, std::numeric_limits<float>::lowest());
        for (uint32_t b = index->cluster_block_[c]; b < index->cluster_block_[c + 1]; ++b) {
          float* lo = d.block_box.data() + size_t(b) * 2 * dims;
          float* hi = lo + dims;
          std::fill(lo, lo + dims, std::numeric_limits<float>::max());
          std::fill(hi, hi + dims, std::numeric_limits<float>::lowest());
          for (uint32_t p = index->block_begin_[b]; p < index->block_begin_[b + 1]; ++p) {
            const float* x = d.projected.data() + size_t(p) * dims;
            for (int j = 0; j < dims; ++j) lo[j] = std::min(lo[j], x[j]), hi[j] = std::max(hi[j], x[j]);
          }
          for (int j = 0; j < dims; ++j) clo[j] = std::min(clo[j], lo[j]), chi[j] = std::max(chi[j], hi[j]);
        }
      }
    });
  }

  // Centroids and radii in each table's full lower-bound space.
  for (int t = 0; t < num_terms; ++t) {
    TermData& d = index->data_[t];
    d.centroids.assign(size_t(clusters) * d.lb_dims, 0.f);
    d.radii.assign(clusters, 0.0);
    cv::parallel_for_(cv::Range(0, clusters), [&](const cv::Range& range) {
      std::vector<double> sum(d.lb_dims);
      for (int c = range.start; c < range.end; ++c) {
        const uint32_t b = index->cluster_begin_[c], e = index->cluster_begin_[c + 1];
        std::fill(sum.begin(), sum.end(), 0.0);
        for (uint32_t p = b; p < e; ++p)
          tables[t]->ForEachLowerBoundPiece(rows_at[t][p], [&](int offset, const float* x, int size) {
            double* s = sum.data() + offset;
            for (int j = 0; j < size; ++j) s[j] += x[j];
          });
        float* centroid = d.centroids.data() + size_t(c) * d.lb_dims;
        for (int j = 0; j < d.lb_dims; ++j) centroid[j] = float(sum[j] / (e - b));
        double radius = 0;
        for (uint32_t p = b; p < e; ++p) {
          double sq = 0;
          tables[t]->ForEachLowerBoundPiece(rows_at[t][p], [&](int offset, const float* x, int size) {
            sq += SquaredL2Double(x, centroid + offset, size);
          });
          radius = std::max(radius, std::sqrt(sq));
        }
        d.radii[c] = radius;
      }
    });
  }
  return index;
}

void ClusterIndex::Project(int term, std::span<const float> lb, std::span<float> out) const {
  data_[term].map.Apply(lb.data(), out.data());
}

double ClusterIndex::CentroidDistance(int term, int cluster, std::span<const float> query_lb) const {
  const TermData& d = data_[term];
  const float* c = d.centroids.data() + size_t(cluster) * d.lb_dims;
  return std::sqrt(SquaredL2Double(query_lb.data(), c, d.lb_dims));
}

size_t ClusterIndex::MemoryBytes() const {
  size_t bytes = (cluster_begin_.capacity() + slots_.capacity() + cluster_block_.capacity() +
                  block_begin_.capacity()) * 4;
  for (const TermData& d : data_)
    bytes += (d.projected.capacity() + d.centroids.capacity() + d.block_box.capacity() +
              d.cluster_box.capacity()) * 4 +
             (d.map.matrix.capacity() + d.radii.capacity()) * 8;
  return bytes;
}

}  // namespace textile::query
