#include "indexer/features/wedge.h"

#include <cmath>
#include <string>

namespace textile::features {

std::vector<FilterSpec> WedgeFilters() {
  std::vector<FilterSpec> filters;
  for (int k = 0; k < kWedgeFilters; ++k) {
    const double centre = k * kWedgeStepDeg;
    filters.push_back({"wedge" + std::to_string(k),
                       [centre](double u, double v) {
                         if (u == 0 && v == 0) return 0.0;
                         const double d = AngularDistanceDeg(FrequencyAngleDeg(u, v), centre, 180);
                         return std::exp(-d * d / (2 * kWedgeSigmaDeg * kWedgeSigmaDeg));
                       },
                       {}});
  }
  return filters;
}

}  // namespace textile::features
