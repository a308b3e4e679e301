#include "indexer/features/polarogram.h"

#include <algorithm>
#include <cmath>

#include "indexer/features/filter_spec.h"

namespace textile::features {

int PolarogramBin(double u, double v) {
  if (u == 0 && v == 0) return -1;
  return std::clamp(int(std::floor(FrequencyAngleDeg(u, v))), 0, kPolarogramBins - 1);
}

}  // namespace textile::features
