#pragma once

#include <vector>

#include "indexer/features/feature_vector.h"
#include "indexer/features/filter_spec.h"

namespace textile::features {

// Leung-Malik filter bank (thesis §7.6.7, Leung & Malik 2001, Varma's makeLMfilters), 49 x 49:
// 18 edge (first derivative) and 18 bar (second derivative) filters of a 3:1 elongated Gaussian
// at scales sqrt(2)^{1,2,3} x 6 orientations (k * 30 deg), then 12 isotropic filters: for each
// sigma in sqrt(2)^{1..4}: Gaussian(sigma), LoG(sigma), LoG(3 sigma) (4 Gaussians, 8 LoG).
// All zero mean and unit L1 (Varma's normalise()). Filter order: edge[scale][orient],
// bar[scale][orient], isotropic. The vector has two parts: the oriented part
// [channel][edge|bar][scale][orient] (axis of 6 bins of 30 deg, period 180) and the isotropic
// part [channel][12].
inline constexpr int kLmSupport = 49;
inline constexpr int kLmScales = 3;
inline constexpr int kLmOrientations = 6;
inline constexpr int kLmOriented = 2 * kLmScales * kLmOrientations;  // 36
inline constexpr int kLmIsotropic = 12;
inline constexpr int kLmFilters = kLmOriented + kLmIsotropic;  // 48
inline constexpr OrientationAxis kLmAxis{kLmOrientations, 1, 30.0};

std::vector<FilterSpec> LeungMalikFilters();

}  // namespace textile::features
