// Decode of one capture image (the decode of the 16-bit PNG captures was half of the
// per-sample work outside the compute): OpenCV's imdecode + colour swap + scale (the path before,
// kept as io::DecodeLinearImageOpenCv) against io::DecodePngLinearRgb's fast path, in the same run,
// on a textile-synth satin capture (4 lights, read noise 0.002, 16-bit RGB PNG as the catalogue
// stores it) at 256 and 512 px; and the read and decode stages of a whole sample. One core.
// Run: build/bin/decode_benchmark
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "indexer/io/diligent_format.h"
#include "indexer/io/png_fast_decode.h"
#include "indexer/synth/capture_renderer.h"
#include "indexer/synth/heightfield.h"
#include "indexer/synth/lights.h"
#include "indexer/synth/textile_spec.h"

namespace textile::io {
namespace {
namespace fs = std::filesystem;

// The first of 4 captures, PNG-encoded exactly as io::WritePhotometricSample writes it.
std::string CapturePng(int size) {
  const synth::GroundTruth truth =
      synth::GenerateSurface(synth::RandomTextileSpec(synth::Weave::kSatin5, 3), size, size, 20);
  synth::RenderOptions render;
  render.noise_sigma = 0.002;
  const std::vector<cv::Mat> images = synth::RenderCaptures(truth, synth::RingLights(4, 45), render);
  std::vector<uchar> png;
  cv::imencode(".png", QuantiseToPng16(images.at(0)), png);
  return {png.begin(), png.end()};
}

// range(0): 0 = OpenCV (before), 1 = the fast path; range(1): the side in pixels.
void BM_DecodeCapture(benchmark::State& state) {
  cv::setNumThreads(1);
  const int size = static_cast<int>(state.range(1));
  const std::string png = CapturePng(size);
  const bool fast = state.range(0) == 1;
  for (auto _ : state) {
    cv::Mat image = fast ? *DecodePngLinearRgb(png) : DecodeLinearImageOpenCv(png, "x.png", "b");
    benchmark::DoNotOptimize(image.data);
  }
  state.SetLabel(fast ? "fast (libdeflate)" : "opencv imdecode");
  state.SetBytesProcessed(state.iterations() * int64_t{size} * size * 6);  // 16-bit RGB pixels
}

BENCHMARK(BM_DecodeCapture)
    ->ArgNames({"fast", "size"})
    ->ArgsProduct({{0, 1}, {256, 512}})
    ->Unit(benchmark::kMillisecond);

// textile-index's read and decode stages for one whole sample (4 lights, mask, light files) as
// the catalogue holds it on disk (the files in the page cache): io::ReadSampleFiles, then
// io::DecodePhotometricSample.
fs::path WriteSampleDir(int size) {
  const synth::GroundTruth truth =
      synth::GenerateSurface(synth::RandomTextileSpec(synth::Weave::kSatin5, 3), size, size, 20);
  synth::RenderOptions render;
  render.noise_sigma = 0.002;
  const std::vector<synth::Light> lights = synth::RingLights(4, 45);
  PhotometricSample sample;
  sample.id = "bench";
  sample.images = synth::RenderCaptures(truth, lights, render);
  for (size_t i = 0; i < lights.size(); ++i) {
    sample.light_directions.push_back(lights[i].direction);
    sample.light_intensities.push_back(lights[i].intensity);
    sample.filenames.push_back("00" + std::to_string(i + 1) + ".png");
  }
  sample.mask = cv::Mat(size, size, CV_8UC1, cv::Scalar(255));
  // Unique per process (another worktree's benchmark may run beside this one).
  const fs::path dir = fs::temp_directory_path() / ("textile_decode_benchmark_" +
                                                    std::to_string(getpid()) + "_" +
                                                    std::to_string(size));
  WritePhotometricSample(dir, sample);
  return dir;
}

void BM_ReadSample(benchmark::State& state) {
  const fs::path dir = WriteSampleDir(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(ReadSampleFiles(dir, "bench"));
  fs::remove_all(dir);
}
BENCHMARK(BM_ReadSample)->ArgName("size")->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);

void BM_DecodeSample(benchmark::State& state) {
  cv::setNumThreads(1);  // textile-index's default (--threads 1)
  const fs::path dir = WriteSampleDir(static_cast<int>(state.range(0)));
  const SampleFiles files = ReadSampleFiles(dir, "bench");
  for (auto _ : state) benchmark::DoNotOptimize(DecodePhotometricSample(files, "bench"));
  fs::remove_all(dir);
}
BENCHMARK(BM_DecodeSample)->ArgName("size")->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace textile::io

BENCHMARK_MAIN();
