#include "indexer/features/leung_malik.h"

#include <cmath>
#include <string>

namespace textile::features {

std::vector<FilterSpec> LeungMalikFilters() {
  std::vector<FilterSpec> filters;
  for (int order = 1; order <= 2; ++order) {
    for (int s = 0; s < kLmScales; ++s) {
      const double scale = std::pow(std::sqrt(2.0), s + 1);
      for (int o = 0; o < kLmOrientations; ++o) {
        filters.push_back(
            {std::string(order == 1 ? "edge" : "bar") + std::to_string(s) + "_" + std::to_string(o),
             {},
             NormaliseKernel(
                 OrientedDerivativeKernel(kLmSupport, scale, order, M_PI * o / kLmOrientations))});
      }
    }
  }
  for (int i = 0; i < 4; ++i) {
    const double sigma = std::pow(std::sqrt(2.0), i + 1);
    filters.push_back(
        {"gauss" + std::to_string(i), {}, NormaliseKernel(GaussianKernel(kLmSupport, sigma))});
    filters.push_back(
        {"log" + std::to_string(i), {}, NormaliseKernel(LogKernel(kLmSupport, sigma))});
    filters.push_back(
        {"log3_" + std::to_string(i), {}, NormaliseKernel(LogKernel(kLmSupport, 3 * sigma))});
  }
  return filters;
}

}  // namespace textile::features
