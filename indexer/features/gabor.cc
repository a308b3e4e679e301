#include "indexer/features/gabor.h"

#include <cmath>
#include <string>

namespace textile::features {

std::vector<FilterSpec> GaborFilters() {
  std::vector<FilterSpec> filters;
  for (int b = 0; b < kGaborBands; ++b) {
    const double rc = 0.75 / double(1 << b);
    const double sr = (2.0 / 3.0 * rc) / kGaborC;
    const double st = 30.0 / kGaborC;
    for (int o = 0; o < kGaborOrientations; ++o) {
      const double centre = 30.0 * o;
      filters.push_back(PolarFilter(
          "gabor" + std::to_string(b) + "_" + std::to_string(o),
          [rc, sr, st, centre](double r, double angle) {
            if (r == 0) return 0.0;  // no angle at DC; the radial term is ~0 there
            const double d = AngularDistanceDeg(angle, centre, 180);
            return ExpFlushingUnderflow(-(r - rc) * (r - rc) / (2 * sr * sr)) *
                   ExpFlushingUnderflow(-d * d / (2 * st * st));
          }));
    }
  }
  return filters;
}

}  // namespace textile::features
