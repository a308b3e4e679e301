// Costs of the synthetic-capture pipeline, for choosing catalogue sizes (docs/design.md, "Model no
// more than a scene needs").
#include <benchmark/benchmark.h>

#include "indexer/synth/capture_renderer.h"
#include "indexer/synth/heightfield.h"
#include "indexer/synth/lights.h"

namespace textile::synth {
namespace {

void BM_GenerateSurface(benchmark::State& state) {
  const TextileSpec spec = RandomTextileSpec(Weave::kTwill22, 1);
  const int size = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(GenerateSurface(spec, size, size, 30));
  state.SetItemsProcessed(state.iterations() * size * size);
}
BENCHMARK(BM_GenerateSurface)->Arg(128)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);

void BM_RenderCaptures(benchmark::State& state) {
  const GroundTruth gt = GenerateSurface(RandomTextileSpec(Weave::kSatin5, 1), 256, 256, 0);
  const std::vector<Light> lights = RingLights(static_cast<int>(state.range(0)), 50);
  RenderOptions options;
  options.noise_sigma = 0.002;
  for (auto _ : state) benchmark::DoNotOptimize(RenderCaptures(gt, lights, options));
  state.SetItemsProcessed(state.iterations() * state.range(0) * 256 * 256);
}
BENCHMARK(BM_RenderCaptures)->Arg(4)->Arg(12)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace textile::synth

BENCHMARK_MAIN();
