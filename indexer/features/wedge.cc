#include "indexer/features/wedge.h"

#include <cmath>
#include <string>

namespace textile::features {

std::vector<FilterSpec> WedgeFilters() {
  std::vector<FilterSpec> filters;
  for (int k = 0; k < kWedgeFilters; ++k) {
    const double centre = k * kWedgeStepDeg;
    filters.push_back(PolarFilter("wedge" + std::to_string(k), [centre](double r, double angle) {
      if (r == 0) return 0.0;
      const double d = AngularDistanceDeg(angle, centre, 180);
      return ExpFlushingUnderflow(-d * d / (2 * kWedgeSigmaDeg * kWedgeSigmaDeg));
    }));
  }
  return filters;
}

}  // namespace textile::features
