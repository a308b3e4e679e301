#pragma once

#include <span>
#include <vector>

namespace textile::features {

// MR4 (thesis §7.6.8, Varma & Zisserman 2005): MR8 at the single oriented scale
// (sigma_x, sigma_y) = (4, 12), Varma's choice for MR4. It reuses the MR8 filters (no extra
// filtering): per channel [Gaussian, LoG, max edge (4, 12), max bar (4, 12)] (4), the maximum
// taken over the orientation energies as for MR8.
inline constexpr int kMr4Outputs = 4;
inline constexpr int kMr4Scale = 2;  // index into MR8's scales (1, 3), (2, 6), (4, 12)

// From the 8 MR8 outputs of one channel.
std::vector<double> CollapseMr4(std::span<const double> mr8_outputs);
// From the 38 MR8 filter energies of one channel (CollapseMr4 of CollapseMr8).
std::vector<double> CollapseMr4FromFilters(std::span<const double> mr8_energies);

// True for the MR8 filters MR4 uses (its oriented scale and the isotropic pair): its figure.
bool Mr4DrawsFilter(int mr8_filter);

}  // namespace textile::features
