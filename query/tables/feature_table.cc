#include "query/tables/feature_table.h"

#include <cmath>
#include <stdexcept>

#include <opencv2/core.hpp>

namespace textile::query {

FeatureTable::FeatureTable(std::shared_ptr<const TableLayout> layout) : layout_(std::move(layout)) {}

void FeatureTable::Reserve(size_t rows) {
  values_.reserve(rows * layout_->dims());
  slots_.reserve(rows);
}

void FeatureTable::Append(uint32_t slot, std::span<const float> values) {
  if (int(values.size()) != layout_->dims())
    throw std::invalid_argument(layout_->key().ToString() + ": vector of " +
                                std::to_string(values.size()) + " values, the table has " +
                                std::to_string(layout_->dims()));
  values_.insert(values_.end(), values.begin(), values.end());
  slots_.push_back(slot);
}

void FeatureTable::Allocate(size_t rows) {
  values_.resize(rows * layout_->dims());
  slots_.assign(rows, 0);
}

void FeatureTable::KeepRuns(const std::vector<std::pair<uint32_t, uint32_t>>& runs) {
  const size_t dims = size_t(layout_->dims());
  size_t out = 0;
  for (const auto& [first, count] : runs) {
    if (first != out) {  // moves left only: runs are in order and out <= first
      std::copy(values_.begin() + first * dims, values_.begin() + (first + count) * dims,
                values_.begin() + out * dims);
      std::copy(slots_.begin() + first, slots_.begin() + first + count, slots_.begin() + out);
    }
    out += count;
  }
  values_.resize(out * dims);
  slots_.resize(out);
}

void FeatureTable::Finalize() {
  const int e = layout_->embedding_dims();
  embedding_.resize(size_t(rows()) * e);  // every row's embedding is written below
  std::vector<double> norms(rows(), 0.0);
  cv::parallel_for_(cv::Range(0, int(rows())), [&](const cv::Range& range) {
    for (int r = range.start; r < range.end; ++r) {
      const auto v = row_values(r);
      double sum = 0;
      for (float x : v) sum += double(x) * x;
      norms[r] = std::sqrt(sum);
      layout_->Embed(v, std::span<float>(embedding_.data() + size_t(r) * e, e));
    }
  });
  max_norm_ = 0;
  for (double n : norms) max_norm_ = std::max(max_norm_, n);
  values_.shrink_to_fit();
  slots_.shrink_to_fit();
}

void FeatureTable::LowerBoundVector(uint32_t row, std::span<float> out) const {
  layout_->LowerBoundVector(row_values(row),
                            {embedding(row), size_t(layout_->embedding_dims())}, out);
}

size_t FeatureTable::MemoryBytes() const {
  return values_.capacity() * sizeof(float) + embedding_.capacity() * sizeof(float) +
         slots_.capacity() * sizeof(uint32_t);
}

}  // namespace textile::query
