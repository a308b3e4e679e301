#include "indexer/features/combined.h"

#include <cmath>
#include <stdexcept>

namespace textile::features {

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
