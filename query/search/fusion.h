#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "query/ranking/fusion_defaults.h"
#include "query/tables/snapshot.h"
#include "query/tables/table_layout.h"

namespace textile::query {

// The fused rankings of the service: query/fusion_defaults.h's contract (D = sum w_m d_m / s_m
// over tables m = (method, data, transform); DefaultFusion; ParseFusion; DistanceScale) applied
// to the loaded tables of a snapshot.

// The tables loaded when none are named (--tables): every table of the store, plus the
// transformed tables the two default fused rankings use whose store table is there.
std::vector<TableKey> DefaultTables(const std::vector<TableKey>& store_tables);
// The data types of a set of tables.
std::vector<features::DataType> DataTypesOf(const std::vector<TableKey>& tables);
// The default ranking of a query, as (table, weight): the catalogue's own (`ranking`, when
// given and the query has a vector of every table it names) or else DefaultFusion for the data
// types both the query (its tables) and the catalogue have.
std::vector<std::pair<TableKey, double>> DefaultFusionTerms(
    const std::vector<TableKey>& query_tables,
    const std::vector<features::DataType>& catalogue_data,
    const CatalogueRanking* ranking = nullptr);
// The catalogue's default for queries with every data type it has (ListMethods, Stats).
std::span<const FusionEntry> CatalogueDefault(const std::vector<TableKey>& loaded,
                                              const CatalogueRanking* ranking);

// Fusion scales s_m = query::DistanceScale over the visible rows of each table: the rows in id
// order over every shard, the pairs of query::ScalePairs, the median of their
// offset-invariant distances (TableLayout::Distance, features::OffsetInvariantDistance).
// A sharded service exchanges ScaleShard (each shard's ids), draws the same pairs everywhere,
// exchanges the rows those pairs name and computes the same scales on every rank.
struct ScaleShard {
  std::vector<std::string> ids;                  // visible sample ids, sorted
  std::map<TableKey, std::vector<bool>> has;     // per table: ids[i] has a row
};
// Where a table's rows of one shard are, in id order (local, not exchanged).
struct ScaleRowRef {
  uint32_t segment = 0;
  int32_t row = 0;
};
struct LocalScaleRows {
  ScaleShard shard;
  std::map<TableKey, std::vector<ScaleRowRef>> rows;
};
LocalScaleRows CollectScaleRows(const Snapshot& snapshot);

// A table's drawn pairs as (shard, index among that shard's rows of the table).
struct ScaleRowId {
  int shard = 0;
  uint32_t index = 0;
  auto operator<=>(const ScaleRowId&) const = default;
};
using ScaleDraw = std::map<TableKey, std::vector<std::pair<ScaleRowId, ScaleRowId>>>;
ScaleDraw DrawScalePairs(const std::vector<ScaleShard>& shards);
// The rows one shard must provide (per table, sorted, unique indices) and their values.
std::map<TableKey, std::vector<uint32_t>> NeededScaleRows(const ScaleDraw& draw, int shard);
std::map<TableKey, std::vector<float>> ScaleRowValues(
    const Snapshot& snapshot, const LocalScaleRows& local,
    const std::map<TableKey, std::vector<uint32_t>>& needed);
// The scales from every shard's needed rows and values (indexed by shard).
std::map<TableKey, double> ScalesFromDraw(
    const ScaleDraw& draw, const std::map<TableKey, std::shared_ptr<const TableLayout>>& layouts,
    const std::vector<std::map<TableKey, std::vector<uint32_t>>>& needed,
    const std::vector<std::map<TableKey, std::vector<float>>>& values);
// All of the above in one process.
std::map<TableKey, double> ComputeScales(const Snapshot& snapshot);

// The default fused rankings' index terms for one segment (coefficients w / s from the segment's
// own rows: they shape clusters only, any positive values keep the search exact).
std::vector<std::vector<IndexTerm>> DefaultFusionIndexes(const Segment& segment);

}  // namespace textile::query
