#include "query/tables/cluster_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "indexer/core/check_option.h"
#include "query/tables/vector_math.h"

namespace textile::query {

void ClusterIndexOptions::Check() const {
  const char* o = "ClusterIndexOptions";
  CheckOption(clusters >= 0, o, "clusters", clusters, "0 (about sqrt(rows)) or more");
  CheckOption(projection_dims >= 1, o, "projection_dims", projection_dims, "at least 1");
  CheckOption(pca_rows >= 1, o, "pca_rows", pca_rows, "at least 1");
  CheckOption(train_rows >= 1, o, "train_rows", train_rows, "at least 1");
  CheckOption(kmeans_iterations >= 1, o, "kmeans_iterations", kmeans_iterations, "at least 1");
  CheckOption(block_rows >= 1, o, "block_rows", block_rows, "at least 1");
}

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
    std::vector<IndexTerm> terms, const IndexMembers& members, const ClusterIndexOptions& options,
    const std::map<TableKey, TableProjection>& projections) {
  std::unique_ptr<ClusterIndex> index(new ClusterIndex());
  const int num_terms = int(terms.size());
  if (members.tables.size() != terms.size() || members.rows.size() != terms.size())
    throw std::invalid_argument("an index's members must have one table and row list per term");
  index->terms_ = std::move(terms);
  std::vector<const TableProjection*> maps(num_terms);
  for (int t = 0; t < num_terms; ++t) maps[t] = &projections.at(index->terms_[t].key);
  index->InitTerms(members, maps);

  int axis_dims = 0;
  cv::Mat features = index->ClusteringFeatures(members, maps, &axis_dims);
  cv::Mat axis_features = features.colRange(0, std::max(1, axis_dims));
  int k = 0;
  const std::vector<int> labels = ClusterLabels(axis_features, options, &k);
  std::vector<uint32_t> position = index->OrderByCluster(labels, k);
  index->SplitClustersIntoBlocks(features, std::max(1, options.block_rows), &position);
  axis_features.release();
  features.release();
  const std::vector<std::vector<int32_t>> rows_at = index->StoreMembers(members, maps, position);
  index->ComputeBoxes();
  index->ComputeCentroids(members.tables, rows_at);
  return index;
}

void ClusterIndex::InitTerms(const IndexMembers& members,
                             const std::vector<const TableProjection*>& maps) {
  data_.resize(maps.size());
  for (size_t t = 0; t < maps.size(); ++t) {
    TermData& d = data_[t];
    d.lb_dims = members.tables[t]->layout().lb_dims();
    d.dims = maps[t]->dims;
    d.map.dims = maps[t]->dims;
    d.map.axes = maps[t]->axes;
    d.map.lb_dims = maps[t]->lb_dims;
    d.map.matrix = maps[t]->matrix;
  }
}

// Columns: every table's axes, then every table's residual, weighted by the terms' coefficients.
// k-means sees the axes only (the first axis_dims columns): a residual norm is no direction, and
// clustering on it (a large value where the axes leave much energy out, as combined's) makes
// shells whose balls are wide; the blocks split on every column, as their boxes bound all of them.
cv::Mat ClusterIndex::ClusteringFeatures(const IndexMembers& members,
                                         const std::vector<const TableProjection*>& maps,
                                         int* axis_dims) const {
  const int n = int(members.slots.size()), num_terms = int(maps.size());
  int feature_dims = 0;
  *axis_dims = 0;
  for (int t = 0; t < num_terms; ++t) feature_dims += maps[t]->dims, *axis_dims += maps[t]->axes;
  const int axes = *axis_dims;
  cv::Mat features(n, std::max(1, feature_dims), CV_32F, cv::Scalar(0));
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      float* f = features.ptr<float>(i);
      float* residual = f + axes;
      for (int t = 0; t < num_terms; ++t) {
        const float* p = maps[t]->rows.data() + size_t(members.rows[t][i]) * maps[t]->dims;
        const float w = float(terms_[t].coefficient);
        for (int j = 0; j < maps[t]->axes; ++j) *f++ = w * p[j];
        for (int j = maps[t]->axes; j < maps[t]->dims; ++j) *residual++ = w * p[j];
      }
    }
  });
  return features;
}

// k-means (k-means++ seeding, on a strided subset of at least 8 rows per cluster) over the
// clustering axes, then every row assigned to its nearest centre; *k: the centres found.
std::vector<int> ClusterIndex::ClusterLabels(const cv::Mat& axis_features,
                                             const ClusterIndexOptions& options, int* k) {
  const int n = axis_features.rows;
  const int train = std::min(n, std::max(1, options.train_rows));
  *k = options.clusters > 0 ? options.clusters : int(std::round(std::sqrt(double(n))));
  *k = std::clamp(*k, 1, std::max(1, n));
  std::vector<int> labels(n, 0);
  if (*k == 1) return labels;
  const int kmeans_rows = std::min(n, std::max(8 * *k, train));
  const int stride = std::max(1, n / kmeans_rows);
  cv::Mat subset;
  for (int i = 0; i < n && subset.rows < kmeans_rows; i += stride)
    subset.push_back(axis_features.row(i));
  cv::Mat subset_labels, centers;
  cv::theRNG().state = options.seed;
  cv::kmeans(subset, std::min(*k, subset.rows), subset_labels,
             cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS,
                              options.kmeans_iterations, 1e-4),
             1, cv::KMEANS_PP_CENTERS, centers);
  *k = centers.rows;
  return Assign(axis_features, centers, options.seed);
}

// Counting sort by cluster, empty clusters dropped: cluster_begin_, and each member's position.
std::vector<uint32_t> ClusterIndex::OrderByCluster(const std::vector<int>& labels, int k) {
  const int n = int(labels.size());
  std::vector<uint32_t> count(k, 0);
  for (int label : labels) ++count[label];
  std::vector<int> renumber(k, -1);
  int clusters = 0;
  for (int c = 0; c < k; ++c)
    if (count[c] > 0) renumber[c] = clusters++;
  cluster_begin_.assign(clusters + 1, 0);
  for (int c = 0; c < k; ++c)
    if (renumber[c] >= 0) cluster_begin_[renumber[c] + 1] = count[c];
  for (int c = 0; c < clusters; ++c) cluster_begin_[c + 1] += cluster_begin_[c];
  std::vector<uint32_t> position(n), next(cluster_begin_.begin(), cluster_begin_.end() - 1);
  for (int i = 0; i < n; ++i) position[i] = next[renumber[labels[i]]]++;
  return position;
}

// Each cluster's rows reordered into blocks (k-d leaves over the clustering features):
// cluster_block_, block_begin_, and the members' positions in the new order.
void ClusterIndex::SplitClustersIntoBlocks(const cv::Mat& features, int block_rows,
                                           std::vector<uint32_t>* position) {
  const int n = int(position->size()), clusters = this->clusters();
  std::vector<int> member_at(n);
  for (int i = 0; i < n; ++i) member_at[(*position)[i]] = i;
  std::vector<std::vector<uint32_t>> block_sizes(clusters);
  cv::parallel_for_(cv::Range(0, clusters), [&](const cv::Range& range) {
    for (int c = range.start; c < range.end; ++c)
      SplitIntoBlocks(features, member_at.data() + cluster_begin_[c],
                      member_at.data() + cluster_begin_[c + 1], block_rows, &block_sizes[c]);
  });
  for (int p = 0; p < n; ++p) (*position)[member_at[p]] = uint32_t(p);
  cluster_block_.assign(1, 0);
  block_begin_.assign(1, 0);
  for (int c = 0; c < clusters; ++c) {
    for (uint32_t size : block_sizes[c]) block_begin_.push_back(block_begin_.back() + size);
    cluster_block_.push_back(uint32_t(block_begin_.size() - 1));
  }
}

// Slots and projected rows in position order; returns each term's table row per position.
std::vector<std::vector<int32_t>> ClusterIndex::StoreMembers(
    const IndexMembers& members, const std::vector<const TableProjection*>& maps,
    const std::vector<uint32_t>& position) {
  const int n = int(position.size()), num_terms = int(maps.size());
  slots_.resize(n);
  std::vector<std::vector<int32_t>> rows_at(num_terms, std::vector<int32_t>(n));
  for (int i = 0; i < n; ++i) {
    slots_[position[i]] = members.slots[i];
    for (int t = 0; t < num_terms; ++t) rows_at[t][position[i]] = members.rows[t][i];
  }
  for (int t = 0; t < num_terms; ++t) {
    TermData& d = data_[t];
    d.projected.resize(size_t(n) * d.dims);
    for (int i = 0; i < n; ++i)
      std::copy_n(maps[t]->rows.data() + size_t(members.rows[t][i]) * d.dims, d.dims,
                  d.projected.data() + size_t(position[i]) * d.dims);
  }
  return rows_at;
}

// Boxes of the blocks and of the clusters in each table's P space.
void ClusterIndex::ComputeBoxes() {
  const int clusters = this->clusters();
  for (TermData& d : data_) {
    const int dims = d.dims;
    const uint32_t blocks = uint32_t(block_begin_.size() - 1);
    d.block_box.resize(size_t(blocks) * 2 * dims);
    d.cluster_box.resize(size_t(clusters) * 2 * dims);
    cv::parallel_for_(cv::Range(0, clusters), [&](const cv::Range& range) {
      for (int c = range.start; c < range.end; ++c) {
        float* clo = d.cluster_box.data() + size_t(c) * 2 * dims;
        float* chi = clo + dims;
        std::fill(clo, clo + dims, std::numeric_limits<float>::max());
        std::fill(chi, chi + dims, std::numeric_limits<float>::lowest());
        for (uint32_t b = cluster_block_[c]; b < cluster_block_[c + 1]; ++b) {
          float* lo = d.block_box.data() + size_t(b) * 2 * dims;
          float* hi = lo + dims;
          std::fill(lo, lo + dims, std::numeric_limits<float>::max());
          std::fill(hi, hi + dims, std::numeric_limits<float>::lowest());
          for (uint32_t p = block_begin_[b]; p < block_begin_[b + 1]; ++p) {
            const float* x = d.projected.data() + size_t(p) * dims;
            for (int j = 0; j < dims; ++j) lo[j] = std::min(lo[j], x[j]), hi[j] = std::max(hi[j], x[j]);
          }
          for (int j = 0; j < dims; ++j) clo[j] = std::min(clo[j], lo[j]), chi[j] = std::max(chi[j], hi[j]);
        }
      }
    });
  }
}

// Centroids and radii in each table's full lower-bound space.
void ClusterIndex::ComputeCentroids(const std::vector<const FeatureTable*>& tables,
                                    const std::vector<std::vector<int32_t>>& rows_at) {
  const int clusters = this->clusters();
  for (size_t t = 0; t < data_.size(); ++t) {
    TermData& d = data_[t];
    d.centroids.assign(size_t(clusters) * d.lb_dims, 0.f);
    d.radii.assign(clusters, 0.0);
    cv::parallel_for_(cv::Range(0, clusters), [&](const cv::Range& range) {
      std::vector<double> sum(d.lb_dims);
      for (int c = range.start; c < range.end; ++c) {
        const uint32_t b = cluster_begin_[c], e = cluster_begin_[c + 1];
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
