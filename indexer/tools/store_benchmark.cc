// What storing a sample costs on the indexer's write paths (docs/benchmarks.md), on a
// realistic 256 x 256 reconstruction (a synthetic satin capture, 4 lights, noise 0.002, least squares):
// encoding its map records (PNG or raw 8-bit maps, with or without the float surface maps), the
// bytes and time RocksDB's block compression takes on them (none / LZ4 / ZSTD), and a sample's
// commit on each write path (one WriteBatch vs its share of an ingested SST batch of 16), all
// in the same run. The CPU column is this thread's time (the machine is shared), the whole
// process's for BM_Store.
#include <algorithm>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>
#include <rocksdb/sst_file_writer.h>

#include "indexer/photometric/reconstruct.h"
#include "indexer/store/feature_store.h"
#include "indexer/store/rocksdb_options.h"
#include "indexer/store/schema.h"
#include "indexer/store/sst_batch.h"
#include "indexer/store/surface_records.h"
#include "indexer/synth/capture_renderer.h"
#include "indexer/synth/heightfield.h"
#include "indexer/synth/lights.h"
#include "indexer/synth/textile_spec.h"

namespace textile::store {
namespace {
namespace fs = std::filesystem;

constexpr int kSize = 256;

const Surface& Sample() {
  static const Surface surface = [] {
    const synth::GroundTruth truth =
        synth::GenerateSurface(synth::RandomTextileSpec(synth::Weave::kSatin5, 3), kSize, kSize, 20);
    const std::vector<synth::Light> lights = synth::RingLights(4, 45);
    synth::RenderOptions render;
    render.noise_sigma = 0.002;
    PhotometricSample sample;
    sample.id = "bench";
    sample.images = synth::RenderCaptures(truth, lights, render);
    for (const auto& light : lights) {
      sample.light_directions.push_back(light.direction);
      sample.light_intensities.push_back(light.intensity);
      sample.filenames.push_back("x.png");
    }
    sample.mask = cv::Mat(kSize, kSize, CV_8UC1, cv::Scalar(255));
    photometric::ReconstructOptions options;
    options.ps.method = photometric::PsMethod::kLeastSquares;
    return photometric::Reconstruct(sample, options);
  }();
  return surface;
}

MapEncoding Encoding(int64_t arg) { return arg ? MapEncoding::kRaw : MapEncoding::kPng; }

SampleRecords Records(MapEncoding encoding, bool float_maps, const std::string& id = "bench") {
  SampleRecords r;
  r.meta.set_id(id);
  r.meta.set_width(kSize);
  r.meta.set_height(kSize);
  r.meta.set_has_geometry(true);
  r.maps = EncodeSurfaceMaps(Sample(), encoding, float_maps);
  return r;
}

std::string Label(int64_t encoding, int64_t float_maps) {
  return std::string(encoding ? "raw" : "png") + (float_maps ? " + float maps" : ", GPU maps only");
}

void BM_EncodeMaps(benchmark::State& state) {
  const MapEncoding encoding = Encoding(state.range(0));
  Sample();  // built once, outside the timing
  for (auto _ : state) benchmark::DoNotOptimize(EncodeSurfaceMaps(Sample(), encoding, state.range(1)));
  size_t bytes = 0;
  for (const auto& m : Records(encoding, state.range(1)).maps) bytes += m.data().size();
  state.counters["record_KiB"] = bytes / 1024.0;
  state.SetLabel(Label(state.range(0), state.range(1)));
}
BENCHMARK(BM_EncodeMaps)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);

// One sample's map rows through SstFileWriter with a block compression: its bytes on disk.
void BM_MapsBlockCompression(benchmark::State& state) {
  const rocksdb::CompressionType kTypes[] = {rocksdb::kNoCompression, rocksdb::kLZ4Compression,
                                             rocksdb::kZSTD};
  const char* kNames[] = {"none", "lz4", "zstd"};
  SampleRows rows = ToRows(Records(Encoding(state.range(0)), state.range(1)));
  std::sort(rows.maps.begin(), rows.maps.end());  // SstFileWriter takes keys in order
  const fs::path file = fs::temp_directory_path() / ("textile_maps_" + std::to_string(getpid()) + ".sst");
  rocksdb::Options options(StoreDbOptions(), StoreColumnFamilyOptions(kMapsCf));
  options.compression = kTypes[state.range(2)];
  uint64_t bytes = 0;
  for (auto _ : state) {
    rocksdb::SstFileWriter writer(rocksdb::EnvOptions(), options);
    if (!writer.Open(file.string()).ok()) state.SkipWithError("open");
    for (const auto& [key, value] : rows.maps) writer.Put(key, value);
    rocksdb::ExternalSstFileInfo info;
    writer.Finish(&info);
    bytes = info.file_size;
  }
  fs::remove(file);
  state.counters["disk_KiB"] = bytes / 1024.0;
  state.SetLabel(Label(state.range(0), state.range(1)) + ", " + kNames[state.range(2)]);
}
BENCHMARK(BM_MapsBlockCompression)
    ->ArgsProduct({{0, 1}, {0, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond);

fs::path BenchDir(const char* name) {
  const fs::path dir = fs::temp_directory_path() /
                       (std::string("textile_store_benchmark_") + name + std::to_string(getpid()));
  fs::remove_all(dir);
  return dir;
}

// A sample's store cost on each write path (Arg 2): 0, the batch path — one WriteBatch per sample
// (WAL, memtable flushes and compactions included as they fall); 1, the SST path — the worker's
// SstBatchWriter and the owner's Ingest, 16 samples a batch. Process CPU: RocksDB's background
// flushes and compactions count.
void BM_Store(benchmark::State& state) {
  constexpr int kBatch = 16;
  const bool sst = state.range(2) != 0;
  const fs::path dir = BenchDir(sst ? "ingest" : "commit");
  {
    auto store = FeatureStore::Open(dir);
    const SampleRecords r = Records(Encoding(state.range(0)), state.range(1));
    SstBatchWriter writer(StagingDir(dir), "bench");
    int64_t i = 0;
    for (auto _ : state) {
      state.PauseTiming();
      SampleRecords copy = r;
      copy.meta.set_id("s" + std::to_string(i++));
      state.ResumeTiming();
      if (!sst) {
        store->Commit(std::move(copy));
        continue;
      }
      writer.Add(std::move(copy), false);
      if (writer.samples() == kBatch) store->Ingest(writer.Finish());
    }
    state.SetLabel(Label(state.range(0), state.range(1)) + (sst ? ", sst" : ", batch"));
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_Store)
    ->ArgsProduct({{0, 1}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->MinTime(2.0);

}  // namespace
}  // namespace textile::store

BENCHMARK_MAIN();
