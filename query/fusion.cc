#include "query/fusion.h"

#include <algorithm>

#include "query/shard.h"

namespace textile::query {

std::vector<FusionEntry> TemporaryEqualWeightFusion(const std::vector<TableKey>& loaded) {
  std::vector<FusionEntry> out;
  for (const TableKey& key : loaded) out.push_back({key, 1.0});
  return out;
}

std::vector<FusionEntry> DefaultFusion(const std::vector<TableKey>& loaded) {
  return TemporaryEqualWeightFusion(loaded);
}

void MergeScaleRows(std::vector<ScaleRow>* rows, size_t max_rows) {
  std::sort(rows->begin(), rows->end(), [](const ScaleRow& a, const ScaleRow& b) {
    return a.hash != b.hash ? a.hash < b.hash : a.id < b.id;
  });
  if (rows->size() > max_rows) rows->resize(max_rows);
}

void AppendScaleRows(const Segment& segment, const std::vector<bool>* hidden, const TableKey& key,
                     size_t max_rows, std::vector<ScaleRow>* rows) {
  const FeatureTable* table = segment.table(key);
  if (!table) return;
  for (uint32_t r = 0; r < table->rows(); ++r) {
    const uint32_t slot = table->slot(r);
    if (hidden && (*hidden)[slot]) continue;
    const auto values = table->row_values(r);
    rows->push_back({IdHash(segment.id(slot)), segment.id(slot), {values.begin(), values.end()}});
    if (rows->size() >= 4 * max_rows) MergeScaleRows(rows, max_rows);
  }
  MergeScaleRows(rows, max_rows);
}

std::vector<ScaleRow> ScaleRows(const Snapshot& snapshot, const TableKey& key, size_t max_rows) {
  std::vector<ScaleRow> rows;
  for (size_t s = 0; s < snapshot.segments.size(); ++s)
    AppendScaleRows(*snapshot.segments[s], snapshot.hidden[s].get(), key, max_rows, &rows);
  return rows;
}

double TemporaryMedianPairScale(const TableLayout& layout, const std::vector<ScaleRow>& rows) {
  std::vector<double> d;
  for (size_t i = 0; i + 1 < rows.size(); i += 2)
    d.push_back(layout.Distance(rows[i].values, rows[i + 1].values).distance);
  if (d.empty()) return 1.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  const double median = d[d.size() / 2];
  return median > 0 ? median : 1.0;
}

double FusionScale(const TableLayout& layout, const std::vector<ScaleRow>& rows) {
  return TemporaryMedianPairScale(layout, rows);
}

std::map<TableKey, double> ComputeScales(const Snapshot& snapshot) {
  std::map<TableKey, double> scales;
  for (const auto& [key, layout] : snapshot.Layouts())
    scales[key] = FusionScale(*layout, ScaleRows(snapshot, key));
  return scales;
}

}  // namespace textile::query

namespace textile::query {

std::vector<std::vector<IndexTerm>> DefaultFusionIndexes(const Segment& segment) {
  std::vector<TableKey> loaded;
  for (const auto& [key, table] : segment.tables()) loaded.push_back(key);
  std::vector<IndexTerm> terms;
  for (const FusionEntry& entry : DefaultFusion(loaded)) {
    const FeatureTable* table = segment.table(entry.key);
    if (!table || !(entry.weight > 0)) continue;
    std::vector<ScaleRow> rows;
    AppendScaleRows(segment, nullptr, entry.key, kScaleRows, &rows);
    terms.push_back({entry.key, entry.weight / FusionScale(table->layout(), rows)});
  }
  if (terms.size() < 2) return {};
  return {terms};
}

}  // namespace textile::query
