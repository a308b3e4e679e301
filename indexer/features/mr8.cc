#include "indexer/features/mr8.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace textile::features {

std::vector<FilterSpec> Mr8Filters() {
  std::vector<FilterSpec> filters;
  for (int order = 1; order <= 2; ++order) {
    for (int s = 0; s < kMrScales; ++s) {
      const double scale = double(1 << s);  // sigma_x = 1, 2, 4; sigma_y = 3 sigma_x
      for (int o = 0; o < kMrOrientations; ++o) {
        filters.push_back(
            {std::string(order == 1 ? "edge" : "bar") + std::to_string(s) + "_" + std::to_string(o),
             {},
             NormaliseKernel(
                 OrientedDerivativeKernel(kMrSupport, scale, order, M_PI * o / kMrOrientations))});
      }
    }
  }
  filters.push_back({"gauss", {}, NormaliseKernel(GaussianKernel(kMrSupport, kMrIsotropicSigma))});
  filters.push_back({"log", {}, NormaliseKernel(LogKernel(kMrSupport, kMrIsotropicSigma))});
  return filters;
}

std::vector<double> CollapseMr8(std::span<const double> e) {
  const int per_type = kMrScales * kMrOrientations;
  std::vector<double> out = {e[2 * per_type], e[2 * per_type + 1]};
  for (int type = 0; type < 2; ++type) {
    for (int s = 0; s < kMrScales; ++s) {
      const auto first = e.begin() + type * per_type + s * kMrOrientations;
      out.push_back(*std::max_element(first, first + kMrOrientations));
    }
  }
  return out;
}

}  // namespace textile::features
