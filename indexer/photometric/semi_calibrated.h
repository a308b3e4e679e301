#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "indexer/core/photometric_sample.h"
#include "indexer/photometric/photometric_stereo.h"
#include "indexer/photometric/sample_reduction.h"

// Semi-calibrated photometric stereo: the light directions are known, the per-light intensities
// are not (Cho, Matsushita, Tai, Kweon, "Semi-calibrated photometric stereo", CVPR 2016 / TPAMI
// 2018). The model I_pi = E_i (l_i . b_p), b_p = rho_p n_p, determines the intensities up to one
// scale from the sample itself.
namespace textile::photometric {

// The paper's linear solution: with t_i = 1 / E_i, every Lambertian observation gives
// I_pi t_i = l_i . b_p, and eliminating b_p per pixel leaves min_t sum_p |(1 - P_p) D_p t|^2
// over |t| = 1 (D_p = diag of the pixel's observations, P_p the projection onto its lights'
// span): t is the eigenvector of the smallest eigenvalue of the n x n sum, one per channel.
// Made robust the way SolvePhotometricStereo's robust mode is: a pixel contributes only
// observations it sees lit by the current fit's normal (l . n > kMinShading), unsaturated, and
// neither among its darkest (cast shadows) nor its brightest (highlights) after division by the
// current intensities. Rounds of select -> solve for t -> robust refit, from the sample's
// intensities (ones when it has none), until no intensity moves by more than 0.5 % (at most 2,
// semi_calibrated.cc says why).
// The free scale is fixed per channel: the estimate's mean over the lights equals the starting
// intensities' mean. Returns the final solve with estimated_intensities and intensity_rounds
// set; throws what SolvePhotometricStereo throws. Collective over the parts of a split sample.
PsResult SolveSemiCalibrated(const PhotometricSample& sample, const PsOptions& options,
                             const SampleReduction& whole = WholeSampleHere());

// One solve for the intensities: the robust linear step above, from the observations `fit`
// selects in `sample` (divided by the sample's intensities for the order statistics). Lights
// with fewer than 16 selected observations in the whole sample keep the sample's intensity.
std::vector<cv::Vec3d> EstimateIntensities(const PhotometricSample& sample, const PsResult& fit,
                                           const SampleReduction& whole = WholeSampleHere());

}  // namespace textile::photometric
