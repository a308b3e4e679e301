#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "query/ranking/catalogue_ranking.h"
#include "query/tables/segment.h"

namespace textile::query {

// Where a visible sample lives in a snapshot.
struct SampleLocation {
  size_t segment = 0;
  uint32_t slot = 0;
};

// One consistent, immutable view of the catalogue (or of one MPI rank's shard of it): the
// segments loaded so far, which of their samples a later segment or a deletion hides, and the
// per-table fusion scales. A query holds a shared_ptr to one snapshot from start to end, so
// catching up with the store never changes an answer under way.
struct Snapshot {
  uint64_t sequence = 0;  // the store's sequence number this view reflects
  std::vector<std::shared_ptr<const Segment>> segments;      // oldest first
  std::vector<std::shared_ptr<const std::vector<bool>>> hidden;  // per segment; null: none
  std::map<TableKey, double> scales;  // fusion scale s_m per table (FusionScale)
  // The catalogue's own default ranking (store::kRankingKey), null when it has none.
  std::shared_ptr<const CatalogueRanking> ranking;

  bool IsHidden(size_t segment, uint32_t slot) const {
    const auto& h = hidden[segment];
    return h && (*h)[slot];
  }
  // The visible sample with this id.
  std::optional<SampleLocation> Find(std::string_view id) const;
  // Visible samples, and visible rows per table.
  size_t Samples() const;
  std::map<TableKey, size_t> TableRows() const;
  // Every table's layout (the first segment that has it).
  std::map<TableKey, std::shared_ptr<const TableLayout>> Layouts() const;
  size_t MemoryBytes() const;
  std::map<TableKey, size_t> TableBytes() const;
};

}  // namespace textile::query
