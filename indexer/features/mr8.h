#pragma once

#include <span>
#include <vector>

#include "indexer/features/filter_spec.h"

namespace textile::features {

// MR8 (thesis §7.6.9, Varma & Zisserman 2005, makeRFSfilters), 49 x 49: edge and bar filters at
// (sigma_x, sigma_y) = (1, 3), (2, 6), (4, 12) x 6 orientations, a Gaussian and a LoG of sigma 10
// (both through Varma's normalise(), as in makeRFSfilters: zero mean and unit L1, so the 49 x 49
// Gaussian of sigma 10 loses its DC and acts as a low band-pass; the mean level is left to the
// ring and histogram methods). Filter order: edge[scale][orient],
// bar[scale][orient], Gaussian, LoG (38).
//
// Reading of "keep the maximum response over orientation": Varma takes the per-pixel maximum of
// |response| over orientation before any statistics; an energy vector has no pixels left, so we
// define each filter's energy O = sum_xy e^2 by Parseval and keep, per scale and type, the
// maximum energy over the 6 orientations. Output per channel: [Gaussian, LoG, edge s1, s2, s3,
// bar s1, s2, s3] (8). Rotation invariant up to the 30 deg orientation sampling.
inline constexpr int kMrSupport = 49;
inline constexpr int kMrScales = 3;
inline constexpr int kMrOrientations = 6;
inline constexpr int kMr8Filters = 2 * kMrScales * kMrOrientations + 2;  // 38
inline constexpr int kMr8Outputs = 8;
inline constexpr double kMrIsotropicSigma = 10.0;

std::vector<FilterSpec> Mr8Filters();

// Collapses the 38 filter energies of one channel into the 8 MR8 outputs.
std::vector<double> CollapseMr8(std::span<const double> energies);

}  // namespace textile::features
