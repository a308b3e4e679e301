#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "query/tables/cluster_index.h"
#include "query/tables/feature_table.h"
#include "query/tables/table_layout.h"

namespace textile::query {

// An immutable set of samples (ids, classes) with their tables and the exact indexes over them.
// A catalogue snapshot is a list of segments: the one loaded at start and small ones for the
// samples that arrived later (Snapshot).
class Segment {
 public:
  uint32_t size() const { return uint32_t(ids_.size()); }
  const std::string& id(uint32_t slot) const { return ids_[slot]; }
  const std::string& class_name(uint32_t slot) const { return classes_[class_of_[slot]]; }
  uint32_t class_index(uint32_t slot) const { return class_of_[slot]; }
  // The class's index in this segment, if any sample has it.
  std::optional<uint32_t> FindClass(std::string_view name) const;
  std::optional<uint32_t> Find(std::string_view id) const;

  const std::map<TableKey, FeatureTable>& tables() const { return tables_; }
  const FeatureTable* table(const TableKey& key) const;
  // Row of a slot in a table, -1 when the sample has no vector there.
  int32_t row(const TableKey& key, uint32_t slot) const;
  // Row of every slot in a table (-1: none); null when no sample has the table.
  const std::vector<int32_t>* rows(const TableKey& key) const;

  const std::vector<std::unique_ptr<ClusterIndex>>& indexes() const { return indexes_; }
  size_t MemoryBytes() const;

 private:
  friend class SegmentBuilder;
  std::vector<std::string> ids_;
  std::vector<uint32_t> class_of_;
  std::vector<std::string> classes_;
  std::unordered_map<std::string_view, uint32_t> slot_of_id_;  // views into ids_
  std::map<TableKey, FeatureTable> tables_;
  std::map<TableKey, std::vector<int32_t>> row_of_slot_;
  std::vector<std::unique_ptr<ClusterIndex>> indexes_;
};

struct SegmentOptions {
  ClusterIndexOptions index;
  // Besides one index per table: an index per set of tables (a fused ranking's), with the
  // coefficients (weight / scale) that shape its clusters, chosen once the segment's tables are
  // complete. Sets naming an absent table are skipped.
  std::function<std::vector<std::vector<IndexTerm>>(const Segment&)> fused_indexes;
  // Progress of a large build (one line per stage with its time); may be empty.
  std::function<void(const std::string&)> log;
};

class SegmentBuilder {
 public:
  // Returns the new sample's slot.
  uint32_t AddSample(std::string id, const std::string& class_name);
  // The layout must equal the table's (the first vector's); throws std::invalid_argument.
  void AddVector(uint32_t slot, const std::shared_ptr<const TableLayout>& layout,
                 std::span<const float> values);
  // Copies a sample with all its vectors from another segment.
  uint32_t AddFrom(const Segment& segment, uint32_t slot);
  // A table built elsewhere (a loader thread), its slots already this builder's.
  void AddTable(FeatureTable table);
  uint32_t size() const { return uint32_t(segment_->ids_.size()); }

  // Embeddings, then indexes; the builder is spent.
  std::shared_ptr<const Segment> Build(const SegmentOptions& options);

 private:
  std::unique_ptr<Segment> segment_ = std::make_unique<Segment>();
  std::unordered_map<std::string, uint32_t> class_ids_;
};

}  // namespace textile::query
