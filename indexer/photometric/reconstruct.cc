#include "indexer/photometric/reconstruct.h"

#include <chrono>
#include <cmath>

#include "indexer/core/timing.h"

namespace textile::photometric {

void NormalsToGradients(const cv::Mat& normal, const cv::Mat& mask, cv::Mat* p, cv::Mat* q,
                        cv::Mat* g) {
  p->create(normal.size(), CV_32FC1);
  q->create(normal.size(), CV_32FC1);
  g->create(normal.size(), CV_32FC1);
  for (int y = 0; y < normal.rows; ++y) {
    const cv::Vec3f* n = normal.ptr<cv::Vec3f>(y);
    const uchar* m = mask.ptr<uchar>(y);
    float* py = p->ptr<float>(y);
    float* qy = q->ptr<float>(y);
    float* gy = g->ptr<float>(y);
    for (int x = 0; x < normal.cols; ++x) {
      float px = 0, qx = 0;
      if (m[x] && n[x][2] > 0) {
        px = std::clamp(-n[x][0] / n[x][2], -kMaxSlope, kMaxSlope);
        qx = std::clamp(-n[x][1] / n[x][2], -kMaxSlope, kMaxSlope);
      }
      py[x] = px;
      qy[x] = qx;
      gy[x] = std::sqrt(px * px + qx * qx);
    }
  }
}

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
  auto start = SteadyClock::now();
  PsResult ps = SolvePhotometricStereo(sample, options.ps);
  const double solve_ms = MsSince(start);

  start = SteadyClock::now();
  Surface surface = BuildSurface(
      sample.id, sample.num_lights(), std::move(ps),
      [&](const cv::Mat& p, const cv::Mat& q) { return SolveHeight(p, q, options.integrator); },
      report);
  if (report) {
    report->solve_ms = solve_ms;
    report->integrate_ms = MsSince(start);
  }
  return surface;
}

}  // namespace textile::photometric
