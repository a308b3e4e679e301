// All methods on all three data types of one 512 x 512 sample: the Parseval path against the
// thesis's per-filter inverse-FFT reference, on one core, and each method alone at 256 and 512 px.
// Prints the ratio after the runs.
#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include "indexer/features/distance.h"
#include "indexer/features/feature_extractor.h"
#include "indexer/features/filter_set.h"
#include "indexer/features/method_registry.h"
#include "tests/testing/procedural_texture.h"

namespace textile::features {
namespace {

constexpr int kSize = 512;

const Surface& Sample(int size = kSize) {
  static const Surface s256 = testing::RenderTexture(testing::RandomTexture(7), 256, 256, 0, "bench");
  static const Surface s512 = testing::RenderTexture(testing::RandomTexture(7), kSize, kSize, 0, "bench");
  return size == 256 ? s256 : s512;
}

void BM_Parseval(benchmark::State& state) {
  const FeatureExtractor extractor;
  extractor.Extract(Sample());  // plans and filters for this size, outside the timing
  for (auto _ : state) benchmark::DoNotOptimize(extractor.Extract(Sample()));
  state.SetLabel(std::to_string(kAllMethods.size()) + " methods x 3 data types, 512x512");
}
BENCHMARK(BM_Parseval)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// One method at a time on all data types (the shared FFTs are paid by each), at 256 and 512 px.
void BM_Method(benchmark::State& state) {
  const FeatureExtractor extractor;
  const Surface& sample = Sample(int(state.range(1)));
  extractor.Extract(sample);
  const Method methods[] = {kAllMethods[state.range(0)]};
  for (auto _ : state)
    benchmark::DoNotOptimize(extractor.Extract(sample, kAllDataTypes, methods));
  state.SetLabel(ToString(methods[0]) + ", " + std::to_string(state.range(1)) + "px");
}
BENCHMARK(BM_Method)
    ->ArgsProduct({benchmark::CreateDenseRange(0, int(kAllMethods.size()) - 1, 1), {256, 512}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.3);

// One offset-invariant comparison of two vectors of a method (albedo), default search.
void BM_Distance(benchmark::State& state) {
  const FeatureExtractor extractor;
  const Method m[] = {kAllMethods[state.range(0)]};
  const DataType d[] = {DataType::kAlbedo};
  const FeatureVector a = extractor.Extract(Sample(), d, m)[0];
  const FeatureVector b =
      extractor.Extract(testing::RenderTexture(testing::RandomTexture(8), kSize, kSize, 0, "b"), d, m)[0];
  for (auto _ : state) benchmark::DoNotOptimize(OffsetInvariantDistance(a, b));
  state.SetLabel(ToString(m[0]));
}
BENCHMARK(BM_Distance)
    ->Arg(2)->Arg(3)->Arg(5)->Arg(8)->Arg(9)->Arg(10)->Arg(11)
    ->Unit(benchmark::kMicrosecond);

// The filter bank of one image size, built once by every process that indexes that size (a
// few % of a short job). FFTW's plans are made before the timing.
void BM_BuildFilterSet(benchmark::State& state) {
  const int size = int(state.range(0));
  const FilterSet first(size, size);
  for (auto _ : state) benchmark::DoNotOptimize(FilterSet(size, size).num_weights());
  state.SetLabel(std::to_string(first.num_filters()) + " filters, " +
                 std::to_string(first.num_weights()) + " weights");
}
BENCHMARK(BM_BuildFilterSet)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_Reference(benchmark::State& state) {
  const FeatureExtractor extractor;
  extractor.Extract(Sample());
  for (auto _ : state)
    benchmark::DoNotOptimize(extractor.ExtractReference(Sample(), kAllDataTypes, kAllMethods));
  state.SetLabel("per-filter FFT -> multiply -> IFFT -> sum of squares");
}
BENCHMARK(BM_Reference)->Unit(benchmark::kMillisecond)->Iterations(1);

// Records each run's time per iteration so main can print the ratio.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      wall_[r.run_name.function_name] = r.GetAdjustedRealTime();
      cpu_[r.run_name.function_name] = r.GetAdjustedCPUTime();
    }
  }
  std::map<std::string, double> wall_, cpu_;
};

}  // namespace
}  // namespace textile::features

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  textile::features::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  for (const auto* ms : {&reporter.wall_, &reporter.cpu_}) {
    if (ms->count("BM_Parseval") && ms->count("BM_Reference")) {
      std::printf("%s time: Parseval %.2f ms, reference %.1f ms per sample: speed-up %.1fx\n",
                  ms == &reporter.wall_ ? "wall" : "CPU", ms->at("BM_Parseval"),
                  ms->at("BM_Reference"), ms->at("BM_Reference") / ms->at("BM_Parseval"));
    }
  }
  benchmark::Shutdown();
  return 0;
}
