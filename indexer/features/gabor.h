#pragma once

#include <vector>

#include "indexer/features/feature_vector.h"
#include "indexer/features/filter_spec.h"

namespace textile::features {

// Gabor filter bank after Jain & Farrokhnia 1991 (thesis §7.6.5, Tables 9-10), defined in the
// frequency plane: 5 radial bands r_c = 3/4, 3/8, 3/16, 3/32, 3/64 with one-octave bandwidth
// sigma_r = (2/3 r_c) / C, times 6 orientations 0, 30, ..., 150 deg with sigma = 30 deg / C,
// C = 2 sqrt(2 ln 2). The angular distance is taken modulo 180 deg, so each filter has the two
// symmetric lobes of a real (even, cosine) Gabor filter. Layout: [band][orientation];
// directional: axis of 6 bins of 30 deg (period 180 deg), stride 1, one block per band.
inline constexpr int kGaborBands = 5;
inline constexpr int kGaborOrientations = 6;
inline constexpr double kGaborC = 2.35482004503;  // 2 sqrt(2 ln 2)
inline constexpr OrientationAxis kGaborAxis{kGaborOrientations, 1, 30.0};

std::vector<FilterSpec> GaborFilters();

}  // namespace textile::features
