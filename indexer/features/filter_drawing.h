#pragma once

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "indexer/features/feature_vector.h"

namespace textile::features {

// The thesis's filter-bank figures (§7.6.3-7.6.10, e.g. Figures 59, 61, 63): the maximum of
// |H(u, v)| over a bank's filters in the frequency plane, DC in the centre, u to the right, v up,
// each axis spanning [-1, 1) of Nyquist, normalised to the bank's peak. The polarogram shows its
// lookup table (bin index, Figure 71). CV_64FC1 in [0, 1], size x size.
cv::Mat FilterBankImage(Method method, int size);

// Writes one colour-mapped PNG per filter bank (ring, wedge, gabor, schmid, leung_malik, mr8,
// mr4, polarogram) into dir as <method>.png; returns the written paths.
std::vector<std::filesystem::path> DrawFilterBanks(const std::filesystem::path& dir,
                                                   int size = 256);

}  // namespace textile::features
