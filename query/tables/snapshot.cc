#include "query/tables/snapshot.h"

namespace textile::query {

std::optional<SampleLocation> Snapshot::Find(std::string_view id) const {
  for (size_t s = segments.size(); s-- > 0;) {
    const auto slot = segments[s]->Find(id);
    if (slot && !IsHidden(s, *slot)) return SampleLocation{s, *slot};
  }
  return std::nullopt;
}

size_t Snapshot::Samples() const {
  size_t n = 0;
  for (size_t s = 0; s < segments.size(); ++s) {
    n += segments[s]->size();
    if (hidden[s])
      for (bool h : *hidden[s]) n -= h;
  }
  return n;
}

std::map<TableKey, size_t> Snapshot::TableRows() const {
  std::map<TableKey, size_t> rows;
  for (size_t s = 0; s < segments.size(); ++s)
    for (const auto& [key, table] : segments[s]->tables()) {
      size_t& n = rows[key];
      for (uint32_t r = 0; r < table.rows(); ++r) n += !IsHidden(s, table.slot(r));
    }
  return rows;
}

std::map<TableKey, std::shared_ptr<const TableLayout>> Snapshot::Layouts() const {
  std::map<TableKey, std::shared_ptr<const TableLayout>> out;
  for (const auto& segment : segments)
    for (const auto& [key, table] : segment->tables()) out.emplace(key, table.layout_ptr());
  return out;
}

size_t Snapshot::MemoryBytes() const {
  size_t bytes = 0;
  for (const auto& segment : segments) bytes += segment->MemoryBytes();
  return bytes;
}

std::map<TableKey, size_t> Snapshot::TableBytes() const {
  std::map<TableKey, size_t> out;
  for (const auto& segment : segments) {
    for (const auto& [key, table] : segment->tables()) out[key] += table.MemoryBytes();
    for (const auto& index : segment->indexes()) {
      // An index's bytes count towards its tables in proportion (a fused index is shared).
      const size_t share = index->MemoryBytes() / index->terms().size();
      for (const IndexTerm& term : index->terms()) out[term.key] += share;
    }
  }
  return out;
}

}  // namespace textile::query
