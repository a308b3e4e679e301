#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "query/eval/curve_analysis.h"

namespace textile::eval {

// Photometric stereo where it fails (docs/evaluation.md, "Stability"): the mean angular error of the
// reconstructed normals against ground truth, for `ls` and `robust`, as one condition of a
// synthetic woven-textile capture is swept away from a nominal one (6 lights in a ring at slant
// 45 deg, read noise 0.2 % of full scale, cast shadows on, Lambertian, calibrated): noise,
// number of lights, slant, coplanarity, shadows (relief depth), specularity, miscalibrated light
// directions and intensities. Each curve is the mean over `textiles` textiles; a capture the
// solver refuses (condition number above --max-condition) is NaN and marks the breaking point.
struct PhotometricSweepOptions {
  uint64_t seed = 1;
  int size = 128;
  int textiles = 3;
  int threads = 1;
  bool quick = false;  // fewer points per sweep
};
std::vector<Sweep> RunPhotometricSweeps(const PhotometricSweepOptions& options);

// Mean angular error on real captures with ground truth (DiLiGenT: every sub-directory of
// `root` holding normal_gt.npy), both methods with all lights, and with evenly spread subsets of
// the lights (photometric::SpreadLightSubset) for the "how few lights" chart.
struct DiligentResult {
  std::string object;
  std::string method;
  int lights = 0;
  double mean_deg = 0;
  double solve_ms = 0;  // CPU
};
std::vector<DiligentResult> RunDiligent(const std::filesystem::path& root,
                                        const std::vector<int>& light_counts, int threads);

// Integration where it fails: height RMSE (px, against height_gt; both zero-mean) of
// Frankot-Chellappa (periodic) and DCT Poisson (Neumann) integration of the exact gradients of
// synthetic textiles, rotated (non-periodic tiles) or at rotation 0 fitted to the tile
// (periodic). x = rotation (deg); the reference is the periodic capture at 0 deg.
struct IntegrationResult {
  Sweep sweep;              // fc and dct RMSE against rotation
  double fc_unfitted = 0;   // rotation 0, spacings not fitted to the tile (non-periodic)
  double dct_unfitted = 0;
  double relief_std = 0;    // mean std of height_gt (px), for scale
  double fc_ms = 0, dct_ms = 0;  // CPU per integration
};
IntegrationResult RunIntegrationStudy(uint64_t seed, int size, int textiles, bool quick, int threads);

}  // namespace textile::eval
