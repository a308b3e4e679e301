#pragma once

#include <vector>

#include "indexer/core/surface.h"
#include "indexer/features/feature_vector.h"

namespace textile::features {

// Colour histogram (thesis §7.6.2, Swain & Ballard 1991): 8 x 8 x 8 bins over [0, 1]^3 of the
// valid pixels (inside the mask, finite), index (b0 * 8 + b1) * 8 + b2, normalised to sum 1.
//  - albedo: divided by the 99.5th percentile of all valid R, G, B values (robust to specular
//    outliers; a sample's exposure or albedo scale does not move its histogram; exact, by a
//    coarse count and a selection within one bin), clamped to
//    [0, 1]. A non-positive percentile (black image) leaves the values as they are.
//  - normal: n mapped from [-1, 1] to [0, 1]. By default the normals are first turned about z by
//    the principal azimuth of (n_x, n_y) (second moments; the sign fixed by a positive third
//    moment along it), so the histogram does not change when the sample rotates (normals rotate
//    in value). canonical_normals = false keeps the thesis's raw (n_x, n_y, n_z) cube.
//  - gradient: 1-D, 512 bins of g over [0, gradient_max) (default 2, a 63 deg slope; larger
//    values go into the last bin).
inline constexpr int kHistogramBinsPerAxis = 8;
inline constexpr int kHistogramBins = 512;

struct HistogramOptions {
  double albedo_percentile = 99.5;
  bool canonical_normals = true;
  double gradient_max = 2.0;
};

// Bin counts (length 512); throws SampleError when no pixel is valid.
std::vector<double> HistogramCounts(const Surface& surface, DataType data,
                                    const HistogramOptions& options);

}  // namespace textile::features
