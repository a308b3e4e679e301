#include "query/search/fusion.h"

#include <algorithm>
#include <set>
#include <stdexcept>

namespace textile::query {
namespace {

const features::DataType kAllData[] = {features::DataType::kAlbedo, features::DataType::kNormal,
                                       features::DataType::kGradient};

std::vector<TableKey> Keys(std::span<const FusionEntry> entries) {
  std::vector<TableKey> out;
  for (const FusionEntry& e : entries) out.push_back(KeyOf(e));
  return out;
}

}  // namespace

std::vector<TableKey> DefaultTables(const std::vector<TableKey>& store_tables) {
  std::set<TableKey> out(store_tables.begin(), store_tables.end());
  for (auto defaults : {DefaultAlbedoFusion(), DefaultPhotometricFusion()})
    for (const TableKey& key : Keys(defaults))
      if (out.count(key.Base())) out.insert(key);
  return {out.begin(), out.end()};
}

std::vector<features::DataType> DataTypesOf(const std::vector<TableKey>& tables) {
  std::vector<features::DataType> out;
  for (features::DataType d : kAllData)
    if (std::any_of(tables.begin(), tables.end(),
                    [&](const TableKey& k) { return k.data == features::ToString(d); }))
      out.push_back(d);
  return out;
}

std::vector<std::pair<TableKey, double>> DefaultFusionTerms(
    const std::vector<TableKey>& query_tables,
    const std::vector<features::DataType>& c, const CatalogueRanking* ranking) {
  if (ranking) {
    // A query has the store tables; a transformed table is computed from its base.
    std::vector<std::pair<TableKey, double>> out;
    for (const FusionEntry& e : ranking->entries) {
      const TableKey key = KeyOf(e);
      if (std::find(query_tables.begin(), query_tables.end(), key.Base()) == query_tables.end() &&
          std::find(query_tables.begin(), query_tables.end(), key) == query_tables.end())
        break;
      out.emplace_back(key, e.weight);
    }
    if (out.size() == ranking->entries.size()) return out;
  }
  const auto q = DataTypesOf(query_tables);
  std::vector<features::DataType> both;
  for (features::DataType d : q)
    if (std::find(c.begin(), c.end(), d) != c.end()) both.push_back(d);
  std::vector<std::pair<TableKey, double>> out;
  for (const FusionEntry& e : DefaultFusion(both)) out.emplace_back(KeyOf(e), e.weight);
  return out;
}

std::span<const FusionEntry> CatalogueDefault(const std::vector<TableKey>& loaded,
                                              const CatalogueRanking* ranking) {
  if (ranking) return ranking->entries;
  return DefaultFusion(DataTypesOf(loaded));
}

LocalScaleRows CollectScaleRows(const Snapshot& snapshot) {
  struct Visible {
    std::string_view id;
    uint32_t segment, slot;
  };
  std::vector<Visible> visible;
  for (size_t s = 0; s < snapshot.segments.size(); ++s) {
    const Segment& seg = *snapshot.segments[s];
    for (uint32_t slot = 0; slot < seg.size(); ++slot)
      if (!snapshot.IsHidden(s, slot)) visible.push_back({seg.id(slot), uint32_t(s), slot});
  }
  const auto by_id = [](const Visible& a, const Visible& b) { return a.id < b.id; };
  if (!std::is_sorted(visible.begin(), visible.end(), by_id))
    std::sort(visible.begin(), visible.end(), by_id);
  LocalScaleRows out;
  out.shard.ids.reserve(visible.size());
  for (const Visible& v : visible) out.shard.ids.emplace_back(v.id);
  for (const auto& [key, layout] : snapshot.Layouts()) {
    std::vector<bool>& has = out.shard.has[key];
    std::vector<ScaleRowRef>& rows = out.rows[key];
    has.resize(visible.size());
    for (size_t i = 0; i < visible.size(); ++i) {
      const int32_t row = snapshot.segments[visible[i].segment]->row(key, visible[i].slot);
      if (row < 0) continue;
      has[i] = true;
      rows.push_back({visible[i].segment, row});
    }
  }
  return out;
}

ScaleDraw DrawScalePairs(const std::vector<ScaleShard>& shards) {
  // Every sample's place in the global id order (shards hold disjoint ids).
  std::vector<std::pair<int, uint32_t>> order;  // (shard, index in its ids)
  for (size_t s = 0; s < shards.size(); ++s)
    for (uint32_t i = 0; i < shards[s].ids.size(); ++i) order.emplace_back(int(s), i);
  if (shards.size() > 1)
    std::sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
      return shards[a.first].ids[a.second] < shards[b.first].ids[b.second];
    });
  std::set<TableKey> tables;
  for (const ScaleShard& shard : shards)
    for (const auto& [key, has] : shard.has) tables.insert(key);
  ScaleDraw draw;
  for (const TableKey& key : tables) {
    // The table's rows in global id order, as (shard, index among the shard's rows).
    std::vector<ScaleRowId> rows;
    std::vector<uint32_t> next(shards.size(), 0);
    for (const auto& [s, i] : order) {
      const auto it = shards[s].has.find(key);
      if (it == shards[s].has.end() || !it->second[i]) continue;
      rows.push_back({s, next[s]++});
    }
    auto& pairs = draw[key];
    for (const auto& [a, b] : ScalePairs(rows.size())) pairs.emplace_back(rows[a], rows[b]);
  }
  return draw;
}

std::map<TableKey, std::vector<uint32_t>> NeededScaleRows(const ScaleDraw& draw, int shard) {
  std::map<TableKey, std::vector<uint32_t>> out;
  for (const auto& [key, pairs] : draw) {
    std::vector<uint32_t>& rows = out[key];
    for (const auto& [a, b] : pairs) {
      if (a.shard == shard) rows.push_back(a.index);
      if (b.shard == shard) rows.push_back(b.index);
    }
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  }
  return out;
}

std::map<TableKey, std::vector<float>> ScaleRowValues(
    const Snapshot& snapshot, const LocalScaleRows& local,
    const std::map<TableKey, std::vector<uint32_t>>& needed) {
  std::map<TableKey, std::vector<float>> out;
  for (const auto& [key, rows] : needed) {
    const auto refs = local.rows.find(key);
    std::vector<float>& values = out[key];
    for (uint32_t r : rows) {
      if (refs == local.rows.end() || r >= refs->second.size())
        throw std::logic_error("scale row " + std::to_string(r) + " of " + key.ToString() +
                               " is not in this shard");
      const ScaleRowRef ref = refs->second[r];
      const auto v = snapshot.segments[ref.segment]->table(key)->row_values(ref.row);
      values.insert(values.end(), v.begin(), v.end());
    }
  }
  return out;
}

std::map<TableKey, double> ScalesFromDraw(
    const ScaleDraw& draw, const std::map<TableKey, std::shared_ptr<const TableLayout>>& layouts,
    const std::vector<std::map<TableKey, std::vector<uint32_t>>>& needed,
    const std::vector<std::map<TableKey, std::vector<float>>>& values) {
  std::map<TableKey, double> scales;
  for (const auto& entry : draw) {
    const TableKey& key = entry.first;  // a plain reference: clang 14 cannot capture a binding
    const auto& pairs = entry.second;
    const auto layout = layouts.find(key);
    if (layout == layouts.end()) throw std::logic_error("no layout of " + key.ToString());
    const size_t dims = size_t(layout->second->dims());
    const auto row = [&](const ScaleRowId& id) {
      const std::vector<uint32_t>& rows = needed.at(id.shard).at(key);
      const size_t at = std::lower_bound(rows.begin(), rows.end(), id.index) - rows.begin();
      return std::span<const float>(values.at(id.shard).at(key)).subspan(at * dims, dims);
    };
    std::vector<double> d;
    d.reserve(pairs.size());
    for (const auto& [a, b] : pairs) d.push_back(layout->second->Distance(row(a), row(b)).distance);
    scales[key] = ScaleFromDistances(std::move(d));
  }
  return scales;
}

std::map<TableKey, double> ComputeScales(const Snapshot& snapshot) {
  const LocalScaleRows local = CollectScaleRows(snapshot);
  const ScaleDraw draw = DrawScalePairs({local.shard});
  const auto needed = NeededScaleRows(draw, 0);
  return ScalesFromDraw(draw, snapshot.Layouts(), {needed},
                        {ScaleRowValues(snapshot, local, needed)});
}

std::vector<std::vector<IndexTerm>> DefaultFusionIndexes(const Segment& segment) {
  std::vector<std::vector<IndexTerm>> out;
  for (auto defaults : {DefaultAlbedoFusion(), DefaultPhotometricFusion()}) {
    std::vector<IndexTerm> terms;
    for (const FusionEntry& e : defaults) {
      const TableKey key = KeyOf(e);
      const FeatureTable* table = segment.table(key);
      if (!table) break;
      // The scale over this segment's rows in row order (any positive value keeps it exact).
      std::vector<double> d;
      for (const auto& [a, b] : ScalePairs(table->rows()))
        d.push_back(table->layout().Distance(table->row_values(uint32_t(a)),
                                             table->row_values(uint32_t(b))).distance);
      terms.push_back({key, e.weight / ScaleFromDistances(std::move(d))});
    }
    if (terms.size() == defaults.size()) out.push_back(std::move(terms));
  }
  return out;
}

}  // namespace textile::query
