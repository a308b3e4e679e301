#include "query/tables/table_layout.h"

#include <cmath>
#include <stdexcept>

#include "indexer/features/method_registry.h"
#include "query/tables/vector_math.h"

namespace textile::query {
namespace {


}  // namespace

std::string ValidMethodNames() { return features::kMethodNames.Joined(); }
std::string ValidDataNames() { return features::kDataTypeNames.Joined(); }

std::string TableKey::ToString() const {
  return transform == Transform::kNone ? method + "/" + data
                                       : method + "/" + data + "~" + query::ToString(transform);
}

TableKey MakeTableKey(std::string_view method, std::string_view data, std::string_view transform) {
  // The name tables' own messages name every valid spelling.
  const features::Method m = features::kMethodNames.Parse(method);
  TableKey key{features::ToString(m), features::ToString(features::kDataTypeNames.Parse(data))};
  if (!transform.empty()) key.transform = ParseTransform(transform);
  if (!Applicable(key.transform, m))
    throw std::invalid_argument("transform " + query::ToString(key.transform) +
                                " does not apply to " + key.method +
                                " (centred: every method but histogram, lbp, clbp; sqrt: histogram)");
  return key;
}

TableKey KeyOf(const FusionEntry& entry) {
  return {features::ToString(entry.method), features::ToString(entry.data), entry.transform};
}

FusionEntry EntryOf(const TableKey& key, double weight) {
  return {features::ParseMethod(key.method), features::ParseDataType(key.data), key.transform,
          weight};
}

bool TableOfFeatureKey(std::string_view key, TableKey* table) {
  const auto first = key.find('/');
  const auto second = first == std::string_view::npos ? first : key.find('/', first + 1);
  if (second == std::string_view::npos) return false;
  *table = {std::string(key.substr(0, first)), std::string(key.substr(first + 1, second - first - 1))};
  return true;
}

TableKey ParseTableKey(std::string_view text) {
  const auto slash = text.find('/');
  if (slash == std::string_view::npos)
    throw std::invalid_argument("table '" + std::string(text) +
                                "' is not METHOD/DATA[~TRANSFORM] (methods: " + ValidMethodNames() +
                                "; data: " + ValidDataNames() + "; transforms: centred, sqrt)");
  const auto tilde = text.find('~', slash);
  const std::string_view transform =
      tilde == std::string_view::npos ? std::string_view() : text.substr(tilde + 1);
  return MakeTableKey(text.substr(0, slash), text.substr(slash + 1, tilde - slash - 1), transform);
}

TableLayout::TableLayout(const features::FeatureVector& example, query::Transform transform)
    : method_(example.method), data_(example.data), transform_(transform),
      dims_(int(example.values.size())), parts_(example.parts) {
  if (!Applicable(transform_, method_))
    throw std::invalid_argument("transform " + ToString(transform_) + " does not apply to " +
                                features::ToString(method_));
  if (parts_.empty()) parts_.push_back({method_, 0, dims_, example.axis});
  for (const features::Part& part : parts_) {
    if (part.axis) {
      const int n = part.axis->length, stride = part.axis->stride;
      if (n <= 0 || stride <= 0 || part.size % (n * stride) != 0)
        throw std::invalid_argument("part size is not a whole number of axis blocks");
      embedding_dims_ += (part.size / n) * (n / 2 + 1);
    } else {
      plain_.push_back({part.offset, part.size});
      plain_dims_ += part.size;
    }
  }
}

TableKey TableLayout::key() const {
  return {features::ToString(method_), features::ToString(data_), transform_};
}

void TableLayout::ApplyTransform(std::span<float> values, std::string_view id) const {
  if (transform_ != Transform::kNone) ApplyInPlace(transform_, method_, data_, parts_, values, id);
}

bool TableLayout::Matches(const features::FeatureVector& v) const {
  if (v.method != method_ || v.data != data_ || int(v.values.size()) != dims_) return false;
  if (v.parts.empty()) return parts_.size() == 1 && parts_[0].axis == v.axis;
  return v.parts == parts_;
}

bool TableLayout::operator==(const TableLayout& other) const {
  return method_ == other.method_ && data_ == other.data_ && transform_ == other.transform_ &&
         dims_ == other.dims_ &&
         parts_ == other.parts_;
}

void TableLayout::Embed(std::span<const float> values, std::span<float> embedding) const {
  if (int(values.size()) != dims_ || int(embedding.size()) != embedding_dims_)
    throw std::invalid_argument("Embed: wrong sizes");
  if (embedding_dims_ == 0) return;
  thread_local std::vector<float> full;
  full.resize(values.size());
  features::InvariantEmbedding(values, parts_, full);
  const float kSqrt2 = float(std::sqrt(2.0));
  size_t out = 0;
  for (const features::Part& part : parts_) {
    if (!part.axis) continue;
    const int n = part.axis->length, s = part.axis->stride;
    const int blocks = part.size / (n * s);
    for (int b = 0; b < blocks; ++b)
      for (int j = 0; j < s; ++j)
        for (int k = 0; k <= n / 2; ++k) {
          const bool mirrored = k != 0 && 2 * k != n;
          const float e = full[size_t(part.offset) + size_t(b) * n * s + size_t(k) * s + j];
          embedding[out++] = mirrored ? e * kSqrt2 : e;
        }
  }
}

void TableLayout::LowerBoundVector(std::span<const float> values, std::span<const float> embedding,
                                   std::span<float> out) const {
  size_t o = 0;
  for (float e : embedding) out[o++] = e;
  for (const PlainRange& range : plain_)
    for (int i = 0; i < range.size; ++i) out[o++] = values[range.offset + i];
}

double TableLayout::LowerBoundSq(std::span<const float> query_lb, const float* row_values,
                                 const float* row_embedding, double limit_sq) const {
  double sum = SquaredL2Double(query_lb.data(), row_embedding, embedding_dims_);
  size_t o = embedding_dims_;
  for (const PlainRange& range : plain_) {
    if (sum > limit_sq) return sum;
    sum += SquaredL2Double(query_lb.data() + o, row_values + range.offset, range.size);
    o += range.size;
  }
  return sum;
}

features::FeatureVector TableLayout::Example() const {
  features::FeatureVector v;
  v.method = method_;
  v.data = data_;
  v.values.assign(dims_, 0.f);
  v.parts = parts_;
  if (parts_.size() == 1) v.axis = parts_[0].axis;
  return v;
}

features::DistanceResult TableLayout::Distance(std::span<const float> query,
                                               std::span<const float> row) const {
  return features::OffsetInvariantDistance(query, row, parts_, method_);
}

}  // namespace textile::query
