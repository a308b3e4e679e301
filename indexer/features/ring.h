#pragma once

#include <vector>

#include "indexer/features/filter_spec.h"

namespace textile::features {

// Ring filter bank (thesis §7.6.3, Randen & Husoy 1999): 20 Gaussian rings
// H = exp(-(r - r_c)^2 / (2 sigma_r^2)), r_c = 0.00, 0.05, ..., 0.95, sigma_r = 0.0125 (fractions
// of Nyquist). The r_c = 0 ring includes the DC term (mean level). Non-directional.
inline constexpr int kRingFilters = 20;
inline constexpr double kRingStep = 0.05;
inline constexpr double kRingSigma = 0.0125;

std::vector<FilterSpec> RingFilters();

}  // namespace textile::features
