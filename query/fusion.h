#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "query/snapshot.h"
#include "query/table_layout.h"

namespace textile::query {

// Fused ranking (issue 8, item 5): fused distance = sum over entries m of
// weight_m * d_m / scale_m, d_m the offset-invariant distance of table m, scale_m a per-table
// scale computed from the stored catalogue, weights fixed (not per query). This file holds the
// mechanics; the default weights and the scale come from the fusion study
// (query/fusion_defaults.h) once it lands.
struct FusionEntry {
  TableKey key;
  double weight = 1;
};

// TEMPORARY, until query/fusion_defaults.h (the fusion study) exists: equal weights over every
// loaded table. Not a measured choice.
std::vector<FusionEntry> TemporaryEqualWeightFusion(const std::vector<TableKey>& loaded);
// The default fused ranking restricted to the tables loaded (today the temporary one above).
std::vector<FusionEntry> DefaultFusion(const std::vector<TableKey>& loaded);

// The rows a table's scale is computed from: up to kScaleRows, those whose ids hash lowest
// (FNV-1a 64, ties by id), so a single process and every split into MPI shards pick the same
// rows (each shard sends its lowest, MergeScaleRows keeps the global lowest).
inline constexpr size_t kScaleRows = 512;
struct ScaleRow {
  uint64_t hash = 0;
  std::string id;
  std::vector<float> values;
};
std::vector<ScaleRow> ScaleRows(const Snapshot& snapshot, const TableKey& key,
                                size_t max_rows = kScaleRows);
// The same from one segment (hidden: per slot, or null).
void AppendScaleRows(const Segment& segment, const std::vector<bool>* hidden, const TableKey& key,
                     size_t max_rows, std::vector<ScaleRow>* rows);
void MergeScaleRows(std::vector<ScaleRow>* rows, size_t max_rows = kScaleRows);

// TEMPORARY scale, until query/fusion_defaults.h: the median offset-invariant distance over the
// disjoint pairs (0, 1), (2, 3), ... of the rows (in hash order, so random pairs); 1 when there
// are fewer than two rows or the median is 0.
double TemporaryMedianPairScale(const TableLayout& layout, const std::vector<ScaleRow>& rows);
// The scale the service uses (today the temporary one above).
double FusionScale(const TableLayout& layout, const std::vector<ScaleRow>& rows);
// Every table's scale from one snapshot (single process).
std::map<TableKey, double> ComputeScales(const Snapshot& snapshot);
// The default fused ranking's index terms for one segment (coefficients from the segment's own
// scales: they shape clusters only, any positive values keep the search exact).
std::vector<std::vector<IndexTerm>> DefaultFusionIndexes(const Segment& segment);

}  // namespace textile::query
