#include "indexer/features/ring.h"

#include <cmath>
#include <string>

namespace textile::features {

std::vector<FilterSpec> RingFilters() {
  std::vector<FilterSpec> filters;
  for (int i = 0; i < kRingFilters; ++i) {
    const double rc = i * kRingStep;
    filters.push_back(PolarFilter("ring" + std::to_string(i), [rc](double r, double) {
      const double d = r - rc;
      return ExpFlushingUnderflow(-d * d / (2 * kRingSigma * kRingSigma));
    }));
  }
  return filters;
}

}  // namespace textile::features
