// Per-stage cost of reconstruction (reading, solve, integration for 512 x 512 with 3 and
// 96 lights). One core: cv::setNumThreads(1). Run: build/bin/photometric_benchmark
#include <filesystem>
#include <string>

#include <unistd.h>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "indexer/io/diligent_format.h"
#include "indexer/photometric/reconstruct.h"

namespace textile::photometric {
namespace {
namespace fs = std::filesystem;

// A 512 x 512 Lambertian capture of a smooth random surface under `lights` lights.
PhotometricSample MakeSample(int lights, int size = 512) {
  PhotometricSample s;
  s.id = "bench";
  cv::Mat h(size, size, CV_32FC1);
  cv::randu(h, 0, 40);
  cv::GaussianBlur(h, h, cv::Size(0, 0), 6);
  cv::Mat gx, gy;
  cv::Sobel(h, gx, CV_32F, 1, 0, 3, 1.0 / 8);
  cv::Sobel(h, gy, CV_32F, 0, 1, 3, -1.0 / 8);
  for (int i = 0; i < lights; ++i) {
    const double t = 2 * M_PI * i / lights, sl = (20 + 30 * ((i * 7) % lights) / double(lights)) * M_PI / 180;
    const cv::Vec3d l(std::cos(t) * std::sin(sl), std::sin(t) * std::sin(sl), std::cos(sl));
    cv::Mat shade = (-gx * l[0] - gy * l[1] + l[2]);
    cv::Mat norm;
    cv::sqrt(gx.mul(gx) + gy.mul(gy) + 1, norm);
    shade = cv::max(shade / norm, 0) * 0.7;
    cv::Mat rgb;
    cv::merge(std::vector<cv::Mat>{shade, shade * 0.9, shade * 0.8}, rgb);
    s.images.push_back(rgb);
    s.light_directions.push_back(l);
    s.light_intensities.push_back({1, 1, 1});
    s.filenames.push_back(std::to_string(i) + ".png");
  }
  s.mask = cv::Mat(size, size, CV_8UC1, cv::Scalar(255));
  return s;
}

void BM_Read(benchmark::State& state) {
  cv::setNumThreads(1);
  const PhotometricSample s = MakeSample(static_cast<int>(state.range(0)));
  // Unique per process (another worktree's benchmark may run beside this one); removed below.
  const fs::path dir = fs::temp_directory_path() / ("textile_bench_read_" +
                                                    std::to_string(getpid()) + "_" +
                                                    std::to_string(state.range(0)));
  io::WritePhotometricSample(dir, s);
  for (auto _ : state) benchmark::DoNotOptimize(io::ReadPhotometricSample(dir, "bench"));
  fs::remove_all(dir);
}

void BM_Solve(benchmark::State& state) {
  cv::setNumThreads(1);
  const PhotometricSample s = MakeSample(static_cast<int>(state.range(0)));
  PsOptions options;
  options.method = state.range(1) ? PsMethod::kRobust : PsMethod::kLeastSquares;
  for (auto _ : state) benchmark::DoNotOptimize(SolvePhotometricStereo(s, options));
}

void BM_Integrate(benchmark::State& state) {
  cv::setNumThreads(1);
  const PhotometricSample s = MakeSample(3);
  const PsResult ps = SolvePhotometricStereo(s, {});
  cv::Mat p, q, g;
  NormalsToGradients(ps.normal, ps.mask, &p, &q, &g);
  const Integrator integrator = state.range(0) ? Integrator::kDctPoisson : Integrator::kFrankotChellappa;
  for (auto _ : state) benchmark::DoNotOptimize(IntegrateGradients(p, q, ps.mask, integrator));
}

// The goal figure: solve + gradients + FC integration of a 3-light 512 x 512 sample, one core.
void BM_ReconstructThreeLights(benchmark::State& state) {
  cv::setNumThreads(1);
  const PhotometricSample s = MakeSample(3);
  for (auto _ : state) benchmark::DoNotOptimize(Reconstruct(s, {}));
}

BENCHMARK(BM_Read)->Arg(3)->Arg(96)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Solve)->Args({3, 0})->Args({96, 0})->Args({96, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Integrate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReconstructThreeLights)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace textile::photometric

BENCHMARK_MAIN();
