#pragma once

#include <vector>

#include "indexer/features/feature_vector.h"
#include "indexer/features/filter_spec.h"

namespace textile::features {

// Wedge filter bank (thesis §7.6.4, Coggins & Jain 1985): 20 Gaussian wedges over orientation
// modulo 180 deg, centres k * 9 deg, sigma 0.05 of a half turn (9 deg),
// H = exp(-d^2 / (2 sigma^2)) with d the angular distance modulo 180. The DC term has no angle and
// is left out (H(0, 0) = 0). Directional: axis of 20 bins of 9 deg (period 180 deg).
inline constexpr int kWedgeFilters = 20;
inline constexpr double kWedgeStepDeg = 9.0;
inline constexpr double kWedgeSigmaDeg = 9.0;
inline constexpr OrientationAxis kWedgeAxis{kWedgeFilters, 1, kWedgeStepDeg};

std::vector<FilterSpec> WedgeFilters();

}  // namespace textile::features
