#include "indexer/features/combined.h"

#include <cmath>
#include <stdexcept>

#include "indexer/features/method_registry.h"

namespace textile::features {
namespace {

// The longest combined vector (3 channels) must fit the thesis's 8 KB (§7.3):
// 512 + 3 * (20 + 20 + 30 + 13 + 48 + 8 + 4 + 360) = 2021 floats = 8084 bytes.
constexpr size_t kCombinedFloats3 = VectorSize(Method::kCombined, 3);
static_assert(kCombinedFloats3 == 2021, "registry and the layout above disagree");
static_assert(kCombinedFloats3 * sizeof(float) <= kMaxVectorBytes, "combined exceeds 8 KB");

}  // namespace

FeatureVector Combine(const std::vector<FeatureVector>& methods) {
  if (methods.empty()) throw std::invalid_argument("Combine: no method vectors");
  FeatureVector out;
  out.id = methods.front().id;
  out.data = methods.front().data;
  out.method = Method::kCombined;
  for (const FeatureVector& fv : methods) {
    if (fv.data != out.data || fv.method == Method::kCombined) {
      throw std::invalid_argument("Combine: mixed data types or nested combined");
    }
    double norm = 0;
    for (float v : fv.values) norm += double(v) * v;
    norm = std::sqrt(norm);
    const int base = int(out.values.size());
    for (float v : fv.values) out.values.push_back(norm > 0 ? float(v / norm) : 0.f);
    for (Part part : fv.parts) {
      part.offset += base;
      out.parts.push_back(part);
    }
    out.raw.insert(out.raw.end(), fv.raw.begin(), fv.raw.end());
  }
  return out;
}

}  // namespace textile::features
