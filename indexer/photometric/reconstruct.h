#pragma once

#include <functional>
#include <string>
#include <vector>

#include "indexer/core/photometric_sample.h"
#include "indexer/core/surface.h"
#include "indexer/photometric/integration.h"
#include "indexer/photometric/photometric_stereo.h"

namespace textile::photometric {

struct ReconstructOptions {
  PsOptions ps;
  Integrator integrator = Integrator::kFrankotChellappa;
  // Estimate the per-light intensities from the sample (SolveSemiCalibrated, semi_calibrated.h)
  // instead of trusting light_intensities.txt, which then only fixes their per-channel mean.
  bool estimate_intensities = false;
};

struct ReconstructReport {
  int pixels = 0;
  int lights = 0;
  double condition_number = 0;
  double rms_residual = 0;
  double rejected_fraction = 0;
  std::vector<int> dropped_images;  // robust mode: whole images found inconsistent (0-based)
  // estimate_intensities: the intensities the solve estimated and used, and its rounds.
  std::vector<cv::Vec3d> estimated_intensities;
  int intensity_rounds = 0;
  double solve_ms = 0;
  double integrate_ms = 0;
  double solve_cpu_ms = 0;      // the calling thread's CPU time (core/timing.h, ThreadCpuMs)
  double integrate_cpu_ms = 0;
};

// Photometric stereo, gradients and integration: the full surface (docs/design.md, "The surface").
// An albedo-only sample gives a surface with its image as albedo and has_geometry = false. Throws
// ReconstructError.
Surface Reconstruct(const PhotometricSample& sample, const ReconstructOptions& options,
                    ReconstructReport* report = nullptr);

// The surface-building step of every reconstruction (Reconstruct, and DistributedReconstruct on
// rank 0): gradients from the solve's normals (textile::NormalsToGradients, core/surface.h), the
// height from `solve_height` up to a constant (SolveHeight, or the slab-parallel FFTW-MPI solve),
// then the zero level (SetZeroLevel); `report`, when given, gets the solve's figures (not the
// timings).
using HeightSolver = std::function<cv::Mat(const cv::Mat& p, const cv::Mat& q)>;
Surface BuildSurface(const std::string& id, int lights, PsResult ps,
                     const HeightSolver& solve_height, ReconstructReport* report = nullptr);

}  // namespace textile::photometric
