#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "query/huge_page_allocator.h"
#include "query/projection.h"
#include "query/table_layout.h"

namespace textile::query {

class Segment;

// A table of an index with the coefficient (fused: weight / scale) it enters distances with.
struct IndexTerm {
  TableKey key;
  double coefficient = 1;
};

struct ClusterIndexOptions {
  int clusters = 0;          // 0: about sqrt(rows)
  int projection_dims = 16;  // per table
  int pca_rows = 4096;       // rows the projection learns from
  int train_rows = 16384;    // rows k-means learns from (at least 8 per cluster)
  int kmeans_iterations = 10;
  uint64_t seed = 1;
};

// The exact pruning structure over a segment's samples that have every table of `terms`
// (DESIGN.md, "Exact offset-invariant search"). In each table's lower-bound space L
// (TableLayout: ||L(a) - L(b)|| <= offset-invariant distance):
//  - clusters (k-means) with centroid c and radius r = max ||L(x) - c|| over members, so every
//    member x has ||L(q) - L(x)|| >= ||L(q) - c|| - r (triangle inequality): a whole cluster is
//    skipped when that bound passes the k-th best distance;
//  - a contractive projection P (the first PCA axes, orthonormal rows, scaled by 1 - 1e-6), so
//    ||P L(q) - P L(x)|| <= ||L(q) - L(x)||: a few floats per row, read in cluster order, checked
//    before a row's full bound. For several tables (a fused ranking) every bound is the
//    coefficient-weighted sum of the tables' bounds.
class ClusterIndex {
 public:
  // projections: every term's table's (ComputeProjection), shared by a segment's indexes.
  static std::unique_ptr<ClusterIndex> Build(
      const Segment& segment, std::vector<IndexTerm> terms, const ClusterIndexOptions& options,
      const std::map<TableKey, TableProjection>& projections);

  const std::vector<IndexTerm>& terms() const { return terms_; }
  int clusters() const { return int(cluster_begin_.size()) - 1; }
  uint32_t begin(int cluster) const { return cluster_begin_[cluster]; }
  uint32_t end(int cluster) const { return cluster_begin_[cluster + 1]; }
  uint32_t slot(uint32_t position) const { return slots_[position]; }
  uint32_t positions() const { return uint32_t(slots_.size()); }

  int projection_dims(int term) const { return data_[term].dims; }
  const float* projection(int term, uint32_t position) const {
    return data_[term].projected.data() + size_t(position) * data_[term].dims;
  }
  // P L(q) of a query's lower-bound vector.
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
    std::vector<float> matrix;      // dims x lb_dims (the table's TableProjection)
    HugeVector<float> projected;    // positions x dims, in cluster order
    std::vector<float> centroids;   // clusters x lb_dims
    std::vector<double> radii;      // clusters
  };
  std::vector<IndexTerm> terms_;
  std::vector<uint32_t> cluster_begin_;
  std::vector<uint32_t> slots_;
  std::vector<TermData> data_;
};

}  // namespace textile::query
