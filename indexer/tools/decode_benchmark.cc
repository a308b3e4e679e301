// Decode of one capture image (issue 11: the decode of the 16-bit PNG captures was half of the
// per-sample overhead): OpenCV's imdecode + colour swap + scale (the path before, kept as
// io::DecodeLinearImageOpenCv) against io::DecodePngLinearRgb's fast path, in the same run, on
// a textile-synth satin capture (4 lights, read noise 0.002, 16-bit RGB PNG as the catalogue
// stores it) at 256 and 512 px. One core. Run: build/bin/decode_benchmark
#include <string>
#include <vector>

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

}  // namespace
}  // namespace textile::io

BENCHMARK_MAIN();
