#pragma once

#include "indexer/features/feature_vector.h"

namespace textile::features {

// Polarogram (thesis §7.6.10, Davis 1981): the power spectrum summed into 360 angular bins of
// 1 deg over [0, 360) through a lookup table of bin per frequency pixel; DC (no angle) is left
// out. Equivalently a bank of 360 indicator filters, which the reference path filters one by
// one. The power spectrum of a real image is point-symmetric, so bins k and k + 180 nearly agree
// and a rotation estimate from this axis is only meaningful modulo 180 deg.
inline constexpr int kPolarogramBins = 360;
inline constexpr OrientationAxis kPolarogramAxis{kPolarogramBins, 1, 1.0};

// Bin of the frequency (u, v) (fractions of Nyquist, y up), or -1 for DC.
int PolarogramBin(double u, double v);
// The same from its polar form: radius = hypot(u, v), angle_deg = FrequencyAngleDeg(u, v).
int PolarogramBinAt(double radius, double angle_deg);

}  // namespace textile::features
