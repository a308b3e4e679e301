#pragma once

#include <complex>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "indexer/core/surface.h"
#include "indexer/features/feature_vector.h"

namespace textile::features {

// The map of a surface that holds a data type's channels: albedo (R, G, B), normal
// (n_x, n_y, n_z) or gradient (g). Empty when the surface lacks it.
const cv::Mat& SourceMap(const Surface& surface, DataType data);
bool HasData(const Surface& surface, DataType data);

// Pixels inside the mask (all pixels when the mask is empty) whose channels are all finite.
cv::Mat ValidMask(const Surface& surface, DataType data);

// Channels ready for the Fourier transform, each rows * cols doubles, row-major. Pixels outside
// the valid mask (mask, NaN, Inf) take the mean of the valid pixels, so they add no texture; with
// a window, each channel becomes mean + (x - mean) * w (w of mean square 1), which keeps the mean
// level and tapers the periodic-boundary seam that would otherwise add a cross of energy along
// the u and v axes that does not rotate with the texture. Throws SampleError naming the
// surface when no pixel is valid.
std::vector<std::vector<double>> PrepareChannels(const Surface& surface, DataType data,
                                                 const std::vector<double>* window);
// The same into caller buffers (one per channel, rows * cols doubles each).
void PrepareChannels(const Surface& surface, DataType data, const std::vector<double>* window,
                     std::span<double* const> out);

// Normal data rotate in value as well as in position: turning the sample by theta turns
// (n_x, n_y) by theta. So the normal channels are analysed as (n_l, n_t, n_z), where, at each
// frequency with unit direction k = (u, v) / |(u, v)|, F_l = k . (F_x, F_y) (the component along
// the wave vector) and F_t = k x (F_x, F_y) (across it). A rotation of the sample then rotates
// the power spectra of n_l, n_t and n_z exactly like those of a scalar image, and
// |F_l|^2 + |F_t|^2 = |F_x|^2 + |F_y|^2. For a height field nearly all energy is in n_l. At DC
// (no direction) F_l carries |(F_x, F_y)| and F_t is 0.
void LongitudinalTransverse(double u, double v, std::complex<double> fx, std::complex<double> fy,
                            std::complex<double>* fl, std::complex<double>* ft);

}  // namespace textile::features
