#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "query/tables/huge_page_allocator.h"
#include "query/tables/projection.h"
#include "query/tables/table_layout.h"

namespace textile::query {

// A table of an index with the coefficient (fused: weight / scale) it enters distances with.
struct IndexTerm {
  TableKey key;
  double coefficient = 1;
};

// The samples an index covers: each one's slot in the segment and, per term, its row in that
// term's table (the segment picks them: the samples that have every term's table).
struct IndexMembers {
  std::vector<const FeatureTable*> tables;  // per term
  std::vector<uint32_t> slots;              // per member
  std::vector<std::vector<int32_t>> rows;   // [term][member]
};

struct ClusterIndexOptions {
  int clusters = 0;          // 0: about sqrt(rows)
  int projection_dims = 16;  // per table
  int pca_rows = 4096;       // rows the projection learns from
  int train_rows = 16384;    // rows k-means learns from (at least 8 per cluster)
  int kmeans_iterations = 10;
  int block_rows = 32;  // rows per block (at most) of a cluster's bounding boxes
  uint64_t seed = 1;

  // Throws std::invalid_argument naming the first bad field.
  void Check() const;
};

// The exact pruning structure over a segment's samples that have every table of `terms`
// (docs/design.md, "Exact offset-invariant search"). In each table's lower-bound space L
// (TableLayout: ||L(a) - L(b)|| <= offset-invariant distance):
//  - clusters (k-means) with centroid c and radius r = max ||L(x) - c|| over members, so every
//    member x has ||L(q) - L(x)|| >= ||L(q) - c|| - r (triangle inequality): a whole cluster is
//    skipped when that bound passes the k-th best distance;
//  - a contractive map P (TableProjection: the first PCA axes, scaled by 1 - 1e-6, and the norm
//    of the residual), so ||P L(q) - P L(x)|| <= ||L(q) - L(x)||: a few floats per row, read in cluster order, checked
//    before a row's full bound;
//  - blocks: each cluster's rows ordered by median splits along the widest axis of P (a k-d
//    tree's leaves, at most block_rows rows each) with their bounding box in P's space, so
//    ||P L(q) - P L(x)|| >= the distance of P L(q) to the box skips a block of rows with one
//    check, and the clusters' boxes (the union of theirs) tighten the cluster bound.
// For several tables (a fused ranking) every bound is the coefficient-weighted sum of the
// tables' bounds.
class ClusterIndex {
 public:
  // projections: every term's table's (ComputeProjection), shared by a segment's indexes.
  static std::unique_ptr<ClusterIndex> Build(
      std::vector<IndexTerm> terms, const IndexMembers& members,
      const ClusterIndexOptions& options, const std::map<TableKey, TableProjection>& projections);

  const std::vector<IndexTerm>& terms() const { return terms_; }
  int clusters() const { return int(cluster_begin_.size()) - 1; }
  uint32_t begin(int cluster) const { return cluster_begin_[cluster]; }
  uint32_t end(int cluster) const { return cluster_begin_[cluster + 1]; }
  uint32_t slot(uint32_t position) const { return slots_[position]; }
  // Blocks of a cluster: [first_block(c), first_block(c + 1)), block b spans positions
  // [block_begin(b), block_begin(b + 1)).
  uint32_t first_block(int cluster) const { return cluster_block_[cluster]; }
  uint32_t block_begin(uint32_t block) const { return block_begin_[block]; }
  // Distance of a projected query (Project) to a block's / a cluster's box in P's space.
  double BlockBound(int term, uint32_t block, std::span<const float> projected) const {
    return BoxDistance(data_[term].block_box, data_[term].dims, block, projected);
  }
  double ClusterBoxBound(int term, int cluster, std::span<const float> projected) const {
    return BoxDistance(data_[term].cluster_box, data_[term].dims, uint32_t(cluster), projected);
  }
  uint32_t positions() const { return uint32_t(slots_.size()); }

  int projection_dims(int term) const { return data_[term].dims; }
  const float* projection(int term, uint32_t position) const {
    return data_[term].projected.data() + size_t(position) * data_[term].dims;
  }
  // f(L(q)) of a query's lower-bound vector (TableProjection: the axes, then the residual).
  void Project(int term, std::span<const float> lb, std::span<float> out) const;
  // ||L(q) - c|| for one table of one cluster, and the bound max(0, ||L(q) - c|| - r).
  double CentroidDistance(int term, int cluster, std::span<const float> query_lb) const;
  double ClusterBound(int term, int cluster, double centroid_distance) const {
    return std::max(0.0, centroid_distance - data_[term].radii[cluster]);
  }
  size_t MemoryBytes() const;

 private:
  struct TermData {
    int lb_dims = 0;
    int dims = 0;                   // projection dims
    TableProjection map;            // the table's f (its rows left out)
    HugeVector<float> projected;    // positions x dims, in cluster order
    std::vector<float> centroids;   // clusters x lb_dims
    std::vector<double> radii;      // clusters
    std::vector<float> block_box;   // blocks x 2 dims
    std::vector<float> cluster_box; // clusters x 2 dims
  };
  // The steps of Build, in order.
  void InitTerms(const IndexMembers& members, const std::vector<const TableProjection*>& maps);
  cv::Mat ClusteringFeatures(const IndexMembers& members,
                             const std::vector<const TableProjection*>& maps, int* axis_dims) const;
  static std::vector<int> ClusterLabels(const cv::Mat& axis_features,
                                        const ClusterIndexOptions& options, int* k);
  std::vector<uint32_t> OrderByCluster(const std::vector<int>& labels, int k);
  void SplitClustersIntoBlocks(const cv::Mat& features, int block_rows,
                               std::vector<uint32_t>* position);
  std::vector<std::vector<int32_t>> StoreMembers(const IndexMembers& members,
                                                 const std::vector<const TableProjection*>& maps,
                                                 const std::vector<uint32_t>& position);
  void ComputeBoxes();
  void ComputeCentroids(const std::vector<const FeatureTable*>& tables,
                        const std::vector<std::vector<int32_t>>& rows_at);

  // boxes: per box, dims lows then dims highs.
  static double BoxDistance(const std::vector<float>& boxes, int dims, uint32_t box,
                            std::span<const float> q) {
    const float* lo = boxes.data() + size_t(box) * 2 * dims;
    const float* hi = lo + dims;
    double sq = 0;
    for (int j = 0; j < dims; ++j) {
      const double gap = std::max({0.0, double(lo[j]) - q[j], double(q[j]) - hi[j]});
      sq += gap * gap;
    }
    return std::sqrt(sq);
  }
  std::vector<IndexTerm> terms_;
  std::vector<uint32_t> cluster_begin_;
  std::vector<uint32_t> cluster_block_;  // clusters + 1
  std::vector<uint32_t> block_begin_;    // blocks + 1
  std::vector<uint32_t> slots_;
  std::vector<TermData> data_;
};

}  // namespace textile::query
