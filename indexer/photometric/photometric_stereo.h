#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "indexer/core/enum_names.h"
#include "indexer/core/photometric_sample.h"
#include "indexer/photometric/sample_reduction.h"

namespace textile::photometric {

enum class PsMethod {
  kLeastSquares,  // Woodham 1980: n k_d = L^+ I per pixel, all observations
  kRobust,        // per-pixel rejection of shadowed and specular observations (see .cc)
};

inline constexpr auto kPsMethodNames = MakeEnumNames<PsMethod>(
    "photometric stereo method", {{PsMethod::kLeastSquares, "ls"}, {PsMethod::kRobust, "robust"}});
PsMethod ParsePsMethod(const std::string& name);  // kPsMethodNames; throws std::invalid_argument
std::string ToString(PsMethod method);

// Shared by every solver here (the robust mode's selection, semi_calibrated.h): an observation
// with a channel at or above kSaturation of full scale is clipped, so not a measurement; one whose
// predicted shading l.n is at or below kMinShading is an attached shadow or grazing light, where
// real BRDFs depart most from Lambert.
inline constexpr float kSaturation = 0.995f;
inline constexpr double kMinShading = 0.2;

struct PsOptions {
  PsMethod method = PsMethod::kLeastSquares;
  // Refuse light sets whose N x 3 matrix has a larger 2-norm condition number (near coplanar).
  // Noise is amplified about in proportion (measured: 0.5 % noise costs ~0.23 deg per unit of
  // condition number), so 50 refuses light sets where such noise would cost over ~10 deg.
  double max_condition_number = 50;
  int num_threads = 0;  // 0: OpenCV's default
};

struct PsResult {
  cv::Mat normal;  // CV_32FC3 unit (n_x, n_y, n_z), zero outside the mask
  cv::Mat albedo;  // CV_32FC3 R, G, B
  cv::Mat mask;    // CV_8UC1: the input mask less pixels that could not be solved
  double condition_number = 0;
  double rms_residual = 0;      // over used observations, luminance, intensity units
  double rejected_fraction = 0; // observations rejected by the robust mode
  int pixels = 0;               // solved pixels (of the whole sample when solved in parts)
  // Robust mode: images dropped whole as inconsistent with the rest (wrong light direction or
  // intensity, corrupt exposure), by index into the sample's lights; the fit excludes them.
  std::vector<int> dropped_images;
  // SolveSemiCalibrated (semi_calibrated.h) only: the intensities it estimated (RGB per light,
  // those the fit used) and the rounds it took; empty and 0 for a calibrated solve.
  std::vector<cv::Vec3d> estimated_intensities;
  int intensity_rounds = 0;
};

// Condition number (sigma_max / sigma_min) of the lights' N x 3 matrix.
double LightConditionNumber(const std::vector<cv::Vec3d>& lights);

// Solves for normals and albedo. Throws ReconstructError (reconstruct_error.h) for an albedo-only
// sample or fewer than 3 lights (kBadInput), ill-conditioned, near-coplanar lights (kIllConditioned,
// reporting the condition number) or when no pixel solves (kNoSolvablePixel).
// `sample` may be one part of a larger sample (a row slab): `whole` then combines what is decided
// over the whole sample, and the result's statistics (pixels, rms_residual, rejected_fraction)
// and dropped_images are the whole sample's, equal on every part. Collective over the parts.
PsResult SolvePhotometricStereo(const PhotometricSample& sample, const PsOptions& options,
                                const SampleReduction& whole = WholeSampleHere());

}  // namespace textile::photometric
