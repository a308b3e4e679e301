#include "indexer/photometric/reconstruct.h"
#include "indexer/core/timing.h"

#include <chrono>
#include <cmath>

namespace textile::photometric {

Surface Reconstruct(const PhotometricSample& sample, const ReconstructOptions& options,
                    ReconstructReport* report) {
  Surface surface;
  surface.id = sample.id;
  if (sample.albedo_only) {
    surface.albedo = sample.images.front().clone();
    surface.mask = sample.mask.clone();
    surface.has_geometry = false;
    if (report) {
      *report = ReconstructReport{};
      report->pixels = cv::countNonZero(surface.mask);
    }
    return surface;
  }
  auto start = SteadyClock::now();
  PsResult ps = SolvePhotometricStereo(sample, options.ps);
  const double solve_ms = MsSince(start);

  start = SteadyClock::now();
  surface.albedo = std::move(ps.albedo);
  surface.normal = std::move(ps.normal);
  surface.mask = std::move(ps.mask);
  NormalsToGradients(surface.normal, surface.mask, &surface.p, &surface.q, &surface.gradient);
  surface.height = IntegrateGradients(surface.p, surface.q, surface.mask, options.integrator);
  surface.has_geometry = true;
  if (report) {
    report->pixels = ps.pixels;
    report->lights = sample.num_lights();
    report->condition_number = ps.condition_number;
    report->rms_residual = ps.rms_residual;
    report->rejected_fraction = ps.rejected_fraction;
    report->dropped_images = ps.dropped_images;
    report->solve_ms = solve_ms;
    report->integrate_ms = MsSince(start);
  }
  return surface;
}

}  // namespace textile::photometric
