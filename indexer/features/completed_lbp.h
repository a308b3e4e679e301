#pragma once

#include <vector>

#include "indexer/core/surface.h"
#include "indexer/features/feature_vector.h"
#include "indexer/features/local_binary_pattern.h"

namespace textile::features {

// Completed local binary patterns, CLBP (Guo, Zhang, Zhang, IEEE TIP 19(6), 2010), on the grey
// image and sampling of local_binary_pattern.h, at the three (P, R) of kLbpRadii. Per centre:
//  - CLBP_S: riu2 of the signs s(g_p - g_c) (the LBP itself, eq. 7);
//  - CLBP_M: riu2 of the magnitudes m_p = |g_p - g_c| thresholded at c_M, the mean of m_p over
//    the image's counted centres and all p (eq. 8-9);
//  - CLBP_C: g_c >= c_I, the mean grey level of the counted centres (eq. 10).
// Per radius the joint S_M/C layout of the paper (section III-C): the CLBP_S histogram (P + 2
// bins) beside the 2-D joint histogram of CLBP_M and CLBP_C ((P + 2) x 2 bins, index m * 2 + c),
// 3 (P + 2) bins, 162 over the three radii. Chosen by measurement on rotated Brodatz
// (textile-eval --skip-synthetic, 1248 queries, 208 gallery tiles): S_M/C P@1 0.989, mAP 0.909
// at 648 bytes; the 3-D joint S/M/C (2 (P + 2)^2 per radius, 2200 bins) 0.993 / 0.926 at 8800
// bytes, over the 8 KB vector limit (kMaxVectorBytes).
inline constexpr int ClbpBins(int points) { return 3 * Riu2Bins(points); }
inline constexpr int kClbpBins = ClbpBins(8) + ClbpBins(16) + ClbpBins(24);  // 162

// Counts per radius, concatenated (kClbpBins values); each radius's block sums to twice its
// number of counted centres (the S and the M/C histograms each count every centre once).
std::vector<double> ClbpCounts(const Surface& surface, DataType data);

}  // namespace textile::features
