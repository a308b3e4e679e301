#include "indexer/photometric/reconstruct.h"

#include <chrono>
#include <cmath>

#include "indexer/core/timing.h"
#include "indexer/photometric/semi_calibrated.h"

namespace textile::photometric {

Surface BuildSurface(const std::string& id, int lights, PsResult ps,
                     const HeightSolver& solve_height, ReconstructReport* report) {
  Surface surface;
  surface.id = id;
  surface.albedo = std::move(ps.albedo);
  surface.normal = std::move(ps.normal);
  surface.mask = std::move(ps.mask);
  NormalsToGradients(surface.normal, surface.mask, &surface.p, &surface.q, &surface.gradient);
  surface.height = solve_height(surface.p, surface.q);
  SetZeroLevel(&surface.height, surface.mask);
  surface.has_geometry = true;
  if (report) {
    report->pixels = ps.pixels;
    report->lights = lights;
    report->condition_number = ps.condition_number;
    report->rms_residual = ps.rms_residual;
    report->rejected_fraction = ps.rejected_fraction;
    report->dropped_images = std::move(ps.dropped_images);
    report->estimated_intensities = std::move(ps.estimated_intensities);
    report->intensity_rounds = ps.intensity_rounds;
  }
  return surface;
}

Surface Reconstruct(const PhotometricSample& sample, const ReconstructOptions& options,
                    ReconstructReport* report) {
  if (sample.albedo_only) {
    Surface surface;
    surface.id = sample.id;
    surface.albedo = sample.images.front().clone();
    surface.mask = sample.mask.clone();
    surface.has_geometry = false;
    if (report) {
      *report = ReconstructReport{};
      report->pixels = cv::countNonZero(surface.mask);
    }
    return surface;
  }
  StageClock clock;
  PsResult ps = options.estimate_intensities ? SolveSemiCalibrated(sample, options.ps)
                                             : SolvePhotometricStereo(sample, options.ps);
  const double solve_ms = clock.wall_ms(), solve_cpu_ms = clock.cpu_ms();

  clock.Restart();
  Surface surface = BuildSurface(
      sample.id, sample.num_lights(), std::move(ps),
      [&](const cv::Mat& p, const cv::Mat& q) { return SolveHeight(p, q, options.integrator); },
      report);
  if (report) {
    report->solve_ms = solve_ms;
    report->integrate_ms = clock.wall_ms();
    report->solve_cpu_ms = solve_cpu_ms;
    report->integrate_cpu_ms = clock.cpu_ms();
  }
  return surface;
}

}  // namespace textile::photometric
