// What the float surface maps (store/surface_records.h) cost per 256 x 256 sample on the indexer's
// store path: encoding the map records, the SampleRecords message a worker rank ships to the
// writer (serialise + parse), and the writer's RocksDB commit, each with and without them
// (Arg 1 / 0), in the same run.
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "indexer/store/feature_store.h"
#include "indexer/store/surface_records.h"
#include "tests/testing/procedural_texture.h"

namespace textile::store {
namespace {
namespace fs = std::filesystem;

constexpr int kSize = 256;

const Surface& Sample() {
  static const Surface s = testing::RenderTexture(testing::RandomTexture(7), kSize, kSize, 0, "bench");
  return s;
}

SampleRecords Records(bool float_maps) {
  SampleRecords r;
  r.meta.set_id("bench");
  r.meta.set_width(kSize);
  r.meta.set_height(kSize);
  r.meta.set_has_geometry(true);
  r.maps = EncodeSurfaceMaps(Sample(), MapEncoding::kPng, float_maps);
  return r;
}

void Label(benchmark::State& state, const SampleRecords& r) {
  size_t bytes = 0;
  for (const auto& m : r.maps) bytes += m.data().size();
  state.SetLabel(std::string(state.range(0) ? "with" : "without") + " float maps, " +
                 std::to_string(bytes / 1024) + " KiB of map data");
}

void BM_EncodeMaps(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(EncodeSurfaceMaps(Sample(), MapEncoding::kPng, state.range(0)));
  Label(state, Records(state.range(0)));
}
BENCHMARK(BM_EncodeMaps)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_ShipRecords(benchmark::State& state) {
  const SampleRecords r = Records(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(SampleRecords::Parse(r.Serialize()));
  Label(state, r);
}
BENCHMARK(BM_ShipRecords)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// One commit per iteration, a new sample id each, into a store on disk (memtable flushes and
// compactions included as they fall).
void BM_Commit(benchmark::State& state) {
  const fs::path dir = fs::temp_directory_path() / ("textile_store_benchmark_" + std::to_string(getpid()));
  fs::remove_all(dir);
  {
    auto store = FeatureStore::Open(dir);
    const SampleRecords r = Records(state.range(0));
    int64_t i = 0;
    for (auto _ : state) {
      state.PauseTiming();
      SampleRecords copy = r;
      copy.meta.set_id("s" + std::to_string(i++));
      state.ResumeTiming();
      store->Commit(std::move(copy));
    }
    Label(state, r);
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_Commit)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace textile::store

BENCHMARK_MAIN();
