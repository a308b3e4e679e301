#include "query/tables/segment.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <stdexcept>

namespace textile::query {
namespace {

// An index over the segment's samples that have every table of `terms`.
std::unique_ptr<ClusterIndex> BuildIndex(const Segment& segment, std::vector<IndexTerm> terms,
                                         const ClusterIndexOptions& options,
                                         const std::map<TableKey, TableProjection>& projections) {
  IndexMembers members;
  for (const IndexTerm& term : terms) {
    const FeatureTable* table = segment.table(term.key);
    if (table == nullptr) throw std::invalid_argument("index over absent table " + term.key.ToString());
    members.tables.push_back(table);
  }
  members.rows.resize(terms.size());
  for (uint32_t slot = 0; slot < segment.size(); ++slot) {
    bool all = true;
    for (size_t t = 0; t < terms.size() && all; ++t) all = segment.row(terms[t].key, slot) >= 0;
    if (!all) continue;
    members.slots.push_back(slot);
    for (size_t t = 0; t < terms.size(); ++t) members.rows[t].push_back(segment.row(terms[t].key, slot));
  }
  return ClusterIndex::Build(std::move(terms), members, options, projections);
}

}  // namespace

std::optional<uint32_t> Segment::FindClass(std::string_view name) const {
  for (uint32_t i = 0; i < classes_.size(); ++i)
    if (classes_[i] == name) return i;
  return std::nullopt;
}

std::optional<uint32_t> Segment::Find(std::string_view id) const {
  auto it = slot_of_id_.find(id);
  if (it == slot_of_id_.end()) return std::nullopt;
  return it->second;
}

const FeatureTable* Segment::table(const TableKey& key) const {
  auto it = tables_.find(key);
  return it == tables_.end() ? nullptr : &it->second;
}

int32_t Segment::row(const TableKey& key, uint32_t slot) const {
  auto it = row_of_slot_.find(key);
  return it == row_of_slot_.end() ? -1 : it->second[slot];
}

const std::vector<int32_t>* Segment::rows(const TableKey& key) const {
  auto it = row_of_slot_.find(key);
  return it == row_of_slot_.end() ? nullptr : &it->second;
}

size_t Segment::MemoryBytes() const {
  size_t bytes = ids_.capacity() * sizeof(std::string) + class_of_.capacity() * sizeof(uint32_t);
  for (const auto& id : ids_)
    if (id.size() >= sizeof(std::string)) bytes += id.capacity() + 1;  // beyond the inline buffer
  bytes += slot_of_id_.size() * (sizeof(std::string_view) + sizeof(uint32_t) + 2 * sizeof(void*));
  for (const auto& [key, table] : tables_) bytes += table.MemoryBytes();
  for (const auto& [key, rows] : row_of_slot_) bytes += rows.capacity() * sizeof(int32_t);
  for (const auto& index : indexes_) bytes += index->MemoryBytes();
  return bytes;
}

uint32_t SegmentBuilder::AddSample(std::string id, const std::string& class_name) {
  Segment& s = *segment_;
  const uint32_t slot = uint32_t(s.ids_.size());
  auto [it, added] = class_ids_.emplace(class_name, uint32_t(s.classes_.size()));
  if (added) s.classes_.push_back(class_name);
  s.ids_.push_back(std::move(id));
  s.class_of_.push_back(it->second);
  return slot;
}

void SegmentBuilder::AddTable(FeatureTable table) {
  const TableKey key = table.layout().key();
  if (!segment_->tables_.emplace(key, std::move(table)).second)
    throw std::invalid_argument("table " + key.ToString() + " added twice");
}

void SegmentBuilder::AddVector(uint32_t slot, const std::shared_ptr<const TableLayout>& layout,
                               std::span<const float> values) {
  Segment& s = *segment_;
  const TableKey key = layout->key();
  auto it = s.tables_.find(key);
  if (it == s.tables_.end()) {
    it = s.tables_.emplace(key, FeatureTable(layout)).first;
  } else if (!(it->second.layout() == *layout)) {
    throw std::invalid_argument("sample '" + s.ids_.at(slot) + "': " + key.ToString() +
                                " vector's layout differs from the table's");
  }
  it->second.Append(slot, values);
}

uint32_t SegmentBuilder::AddFrom(const Segment& from, uint32_t slot) {
  const uint32_t to = AddSample(from.id(slot), from.class_name(slot));
  for (const auto& [key, table] : from.tables()) {
    const int32_t row = from.row(key, slot);
    if (row >= 0) AddVector(to, table.layout_ptr(), table.row_values(row));
  }
  return to;
}

std::shared_ptr<const Segment> SegmentBuilder::Build(const SegmentOptions& options) {
  std::unique_ptr<Segment> s = std::move(segment_);
  segment_ = std::make_unique<Segment>();
  // Builds of more than a few thousand samples report each stage with its time.
  const bool verbose = options.log && s->ids_.size() >= 10000;
  auto start = std::chrono::steady_clock::now();
  std::clock_t cpu_start = std::clock();
  auto stage = [&](const std::string& what) {
    const auto now = std::chrono::steady_clock::now();
    const std::clock_t cpu = std::clock();
    if (verbose) {
      char times[64];
      std::snprintf(times, sizeof(times), " (%.2f s, %.2f s CPU)",
                    std::chrono::duration<double>(now - start).count(),
                    double(cpu - cpu_start) / CLOCKS_PER_SEC);
      options.log("segment of " + std::to_string(s->ids_.size()) + " samples: " + what + times);
    }
    start = now;
    cpu_start = cpu;
  };
  for (uint32_t slot = 0; slot < s->ids_.size(); ++slot) {
    if (!s->slot_of_id_.emplace(s->ids_[slot], slot).second)
      throw std::invalid_argument("sample id '" + s->ids_[slot] + "' twice in one segment");
  }
  for (auto& [key, table] : s->tables_) {
    table.Finalize();
    std::vector<int32_t>& rows = s->row_of_slot_[key];
    rows.assign(s->ids_.size(), -1);
    for (uint32_t r = 0; r < table.rows(); ++r) {
      if (rows[table.slot(r)] >= 0)
        throw std::invalid_argument("sample '" + s->ids_[table.slot(r)] + "' has two " +
                                    key.ToString() + " vectors");
      rows[table.slot(r)] = int32_t(r);
    }
    stage(key.ToString() + " embeddings");
  }
  std::map<TableKey, TableProjection> projections;
  for (const auto& [key, table] : s->tables_) {
    projections[key] =
        ComputeProjection(table, options.index.projection_dims, options.index.pca_rows);
    stage(key.ToString() + " projection");
  }
  for (const auto& [key, table] : s->tables_) {
    s->indexes_.push_back(BuildIndex(*s, {{key, 1.0}}, options.index, projections));
    stage(key.ToString() + " index, " + std::to_string(s->indexes_.back()->clusters()) +
          " clusters");
  }
  const auto fused = options.fused_indexes ? options.fused_indexes(*s)
                                           : std::vector<std::vector<IndexTerm>>{};
  for (const auto& terms : fused) {
    bool present = terms.size() > 1;
    for (const IndexTerm& term : terms) present = present && s->table(term.key) != nullptr;
    if (!present) continue;
    s->indexes_.push_back(BuildIndex(*s, terms, options.index, projections));
    stage("fused index of " + std::to_string(terms.size()) + " tables, " +
          std::to_string(s->indexes_.back()->clusters()) + " clusters");
  }
  return std::shared_ptr<const Segment>(std::move(s));
}

}  // namespace textile::query
