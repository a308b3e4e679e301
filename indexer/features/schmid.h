#pragma once

#include <vector>

#include "indexer/features/filter_spec.h"

namespace textile::features {

// Schmid filter bank (thesis §7.6.6, Schmid 2001, Varma's makeSfilters): 13 isotropic kernels
// F(r; s, t) = F0 + cos(pi t r / s) exp(-r^2 / (2 s^2)), r in pixels, 49 x 49, zero mean
// (that is F0) and unit L1 norm. Non-directional.
inline constexpr int kSchmidFilters = 13;
inline constexpr int kSchmidSupport = 49;

std::vector<FilterSpec> SchmidFilters();

}  // namespace textile::features
