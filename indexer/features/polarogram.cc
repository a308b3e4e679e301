#include "indexer/features/polarogram.h"

#include <algorithm>
#include <cmath>

#include "indexer/features/filter_spec.h"

namespace textile::features {

int PolarogramBin(double u, double v) {
  return PolarogramBinAt(std::hypot(u, v), FrequencyAngleDeg(u, v));
}

int PolarogramBinAt(double radius, double angle_deg) {
  if (radius == 0) return -1;  // DC: hypot is 0 only there
  return std::clamp(int(std::floor(angle_deg)), 0, kPolarogramBins - 1);
}

}  // namespace textile::features
