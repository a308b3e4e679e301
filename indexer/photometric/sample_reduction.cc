#include "indexer/photometric/sample_reduction.h"

#include <algorithm>

namespace textile::photometric {

void SampleReduction::Sum(std::vector<double>*) const {}

std::vector<float> SampleReduction::Select(std::vector<std::vector<float>>* values,
                                           const std::vector<int64_t>& k) const {
  std::vector<float> out(values->size());
  for (size_t i = 0; i < values->size(); ++i) {
    std::vector<float>& v = (*values)[i];
    std::nth_element(v.begin(), v.begin() + k[i], v.end());
    out[i] = v[k[i]];
  }
  return out;
}

const SampleReduction& WholeSampleHere() {
  static const SampleReduction serial;
  return serial;
}

}  // namespace textile::photometric
