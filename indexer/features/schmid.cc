#include "indexer/features/schmid.h"

#include <cmath>
#include <string>
#include <utility>

namespace textile::features {

std::vector<FilterSpec> SchmidFilters() {
  static constexpr std::pair<int, int> kScales[kSchmidFilters] = {
      {2, 1}, {4, 1}, {4, 2},  {6, 1},  {6, 2},  {6, 3}, {8, 1},
      {8, 2}, {8, 3}, {10, 1}, {10, 2}, {10, 3}, {10, 4}};
  std::vector<FilterSpec> filters;
  const int h = (kSchmidSupport - 1) / 2;
  for (const auto& [s, t] : kScales) {
    cv::Mat k(kSchmidSupport, kSchmidSupport, CV_64FC1);
    for (int r = 0; r < kSchmidSupport; ++r) {
      for (int c = 0; c < kSchmidSupport; ++c) {
        const double rad = std::hypot(double(c - h), double(h - r));
        k.at<double>(r, c) = std::cos(rad * M_PI * t / s) * std::exp(-rad * rad / (2.0 * s * s));
      }
    }
    filters.push_back(
        {"schmid" + std::to_string(s) + "_" + std::to_string(t), {}, NormaliseKernel(k)});
  }
  return filters;
}

}  // namespace textile::features
