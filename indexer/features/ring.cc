#include "indexer/features/ring.h"

#include <cmath>
#include <string>

namespace textile::features {

std::vector<FilterSpec> RingFilters() {
  std::vector<FilterSpec> filters;
  for (int i = 0; i < kRingFilters; ++i) {
    const double rc = i * kRingStep;
    filters.push_back({"ring" + std::to_string(i),
                       [rc](double u, double v) {
                         const double d = std::hypot(u, v) - rc;
                         return std::exp(-d * d / (2 * kRingSigma * kRingSigma));
                       },
                       {}});
  }
  return filters;
}

}  // namespace textile::features
