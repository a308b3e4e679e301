#include "indexer/photometric/sample_reduction.h"

#include <algorithm>

#include <opencv2/core.hpp>

namespace textile::photometric {

void SampleReduction::Sum(std::vector<double>*) const {}

std::vector<float> SampleReduction::Select(std::vector<std::vector<float>>* values,
                                           const std::vector<int64_t>& k) const {
  std::vector<float> out(values->size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(values->size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      std::vector<float>& v = (*values)[i];
      std::nth_element(v.begin(), v.begin() + k[i], v.end());
      out[i] = v[k[i]];
    }
  });
  return out;
}

const SampleReduction& WholeSampleHere() {
  static const SampleReduction serial;
  return serial;
}

}  // namespace textile::photometric
