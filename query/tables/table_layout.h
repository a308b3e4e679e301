#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "indexer/features/distance.h"
#include "indexer/features/feature_vector.h"
#include "query/ranking/distance_transform.h"
#include "query/ranking/fusion_defaults.h"

namespace textile::query {

// Names one loaded table: a (method, data) table of the feature store, its vectors passed
// through a distance transform when loaded (query/distance_transform.h): "gabor/normal",
// "ring/albedo~centred" (query::TableName's spelling).
struct TableKey {
  std::string method;
  std::string data;
  Transform transform = Transform::kNone;

  std::string ToString() const;
  // The store's table it is read from (no transform).
  TableKey Base() const { return {method, data}; }
  auto operator<=>(const TableKey&) const = default;
};

// Parses "method/data[~transform]"; throws std::invalid_argument naming the valid method, data
// and transform names, or saying the transform does not apply to the method.
TableKey ParseTableKey(std::string_view text);
// Checks a method, a data and a transform name (empty: none; features' name tables); throws
// std::invalid_argument naming the valid ones.
TableKey MakeTableKey(std::string_view method, std::string_view data,
                      std::string_view transform = {});
// The table of a fusion entry, and back (weight w).
TableKey KeyOf(const FusionEntry& entry);
FusionEntry EntryOf(const TableKey& key, double weight);
// The table of a feature store key "method/data/id" (store/schema.h); false for other shapes.
bool TableOfFeatureKey(std::string_view key, TableKey* table);
std::string ValidMethodNames();  // "histogram, ring, ..."
std::string ValidDataNames();    // "albedo, normal, gradient"

// The layout every vector of one table shares, and the rotation-invariant lower-bound space
// derived from it (docs/design.md, "Exact offset-invariant search"). A circular shift along an
// orientation axis changes only the phases of the sequence's DFT, so with
// E(x) = |DFT(x)| / sqrt(n) per axis sequence, ||E(a) - E(b)|| <= min_shift ||a - shift(b)||
// (features::InvariantEmbedding). For real x, |X_k| = |X_{n-k}|, so the space keeps only
// k = 0..n/2 and weighs the bins that stand for two by sqrt(2): distances are unchanged and
// the stored embedding is about half the axis parts' size. Parts without an axis enter the
// space as their values (not copied: LowerBoundSq reads them from the row's values).
class TableLayout {
 public:
  // The layout of `example`'s table, its rows passed through `transform` when loaded.
  explicit TableLayout(const features::FeatureVector& example,
                       Transform transform = Transform::kNone);

  features::Method method() const { return method_; }
  features::DataType data() const { return data_; }
  Transform transform() const { return transform_; }
  TableKey key() const;
  // The table's transform applied to a vector of this layout, in place (`id` names it in errors).
  void ApplyTransform(std::span<float> values, std::string_view id = {}) const;
  int dims() const { return dims_; }
  const std::vector<features::Part>& parts() const { return parts_; }
  bool directional() const { return embedding_dims_ > 0; }
  // Same method, data, length and parts.
  bool Matches(const features::FeatureVector& v) const;
  bool operator==(const TableLayout& other) const;

  // Compact invariant embedding of the axis parts (embedding_dims() values).
  int embedding_dims() const { return embedding_dims_; }
  void Embed(std::span<const float> values, std::span<float> embedding) const;
  // The whole lower-bound space (lb_dims() values): the embedding, then the non-axis values.
  int lb_dims() const { return embedding_dims_ + plain_dims_; }
  void LowerBoundVector(std::span<const float> values, std::span<const float> embedding,
                        std::span<float> out) const;
  // Calls fn(offset, data, size) for each contiguous piece of a row's lower-bound vector (the
  // embedding, then each non-axis range of its values), so a million rows are summed or
  // projected without copying each into a vector first.
  template <typename Fn>
  void ForEachLowerBoundPiece(const float* row_values, const float* row_embedding, Fn fn) const {
    int offset = 0;
    if (embedding_dims_ > 0) fn(0, row_embedding, embedding_dims_);
    offset = embedding_dims_;
    for (const PlainRange& range : plain_) {
      fn(offset, row_values + range.offset, range.size);
      offset += range.size;
    }
  }
  // Squared lower-bound distance of a query (lower-bound vector) to a stored row (values and
  // embedding); returns early once the sum passes limit_sq.
  double LowerBoundSq(std::span<const float> query_lb, const float* row_values,
                      const float* row_embedding, double limit_sq) const;

  // A vector of this layout with all values 0 (to ship a layout between processes).
  features::FeatureVector Example() const;

  // The offset-invariant distance (features::OffsetInvariantDistance, the one code path).
  features::DistanceResult Distance(std::span<const float> query, std::span<const float> row) const;

 private:
  struct PlainRange {
    int offset;  // in values
    int size;
  };
  features::Method method_;
  features::DataType data_;
  Transform transform_ = Transform::kNone;
  int dims_ = 0;
  std::vector<features::Part> parts_;
  std::vector<PlainRange> plain_;
  int embedding_dims_ = 0;
  int plain_dims_ = 0;
};

}  // namespace textile::query
