#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "query/tables/huge_page_allocator.h"
#include "query/tables/table_layout.h"

namespace textile::query {

// One (method, data) table of a segment in memory: every row's values (float32, as stored, so a
// distance here equals a brute-force scan's bit for bit) and its compact invariant embedding,
// each in one contiguous array; rows refer to the segment's sample slots.
class FeatureTable {
 public:
  explicit FeatureTable(std::shared_ptr<const TableLayout> layout);

  const TableLayout& layout() const { return *layout_; }
  const std::shared_ptr<const TableLayout>& layout_ptr() const { return layout_; }
  uint32_t rows() const { return uint32_t(slots_.size()); }
  const float* values(uint32_t row) const { return values_.data() + size_t(row) * layout_->dims(); }
  std::span<const float> row_values(uint32_t row) const {
    return {values(row), size_t(layout_->dims())};
  }
  const float* embedding(uint32_t row) const {
    return embedding_.data() + size_t(row) * layout_->embedding_dims();
  }
  uint32_t slot(uint32_t row) const { return slots_[row]; }
  // The largest row norm (bounds the rounding of lower bounds, see Searcher).
  double max_norm() const { return max_norm_; }
  // The row's full lower-bound vector (layout().lb_dims() floats).
  void LowerBoundVector(uint32_t row, std::span<float> out) const;
  // TableLayout::ForEachLowerBoundPiece of a row.
  template <typename Fn>
  void ForEachLowerBoundPiece(uint32_t row, Fn fn) const {
    layout_->ForEachLowerBoundPiece(values(row), embedding(row), fn);
  }
  size_t MemoryBytes() const;

  // Building: rows in any slot order, then Finalize once (embeddings in `threads` threads).
  void Reserve(size_t rows);
  void Append(uint32_t slot, std::span<const float> values);
  void Finalize();
  // Building from several threads: rows allocated up front (not zeroed: every row used is
  // written), each thread writing its own rows in place, then the unused rows between the
  // threads' runs closed in place.
  void Allocate(size_t rows);
  float* mutable_values(uint32_t row) { return values_.data() + size_t(row) * layout_->dims(); }
  void set_slot(uint32_t row, uint32_t slot) { slots_[row] = slot; }
  void KeepRuns(const std::vector<std::pair<uint32_t, uint32_t>>& runs);  // (first row, count)

 private:
  std::shared_ptr<const TableLayout> layout_;
  HugeVector<float> values_;
  HugeVector<float> embedding_;
  std::vector<uint32_t> slots_;
  double max_norm_ = 0;
};

}  // namespace textile::query
