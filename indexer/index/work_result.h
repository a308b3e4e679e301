#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "indexer/core/timing.h"
#include "indexer/store/sst_batch.h"

namespace textile::index {

// The stages of indexing one sample (the job summary's stages, docs/indexing.md).
enum class Stage : int {
  kHash = 0,   // content hash over the bytes read (resume check)
  kRead,       // reading the input files (once: hashed, then decoded from the same bytes)
  kDecode,     // decoding the images, the mask and the light files
  kSolve,      // photometric stereo
  kIntegrate,  // gradients and integration to a heightmap
  kFeatures,   // feature extraction
  kMaps,       // GPU maps and float surface maps encoded as Map records
  kStore,      // metadata, serialisation, SST writing or shipping + commit, ingest
};
inline constexpr int kNumStages = 8;
inline constexpr std::array<std::string_view, kNumStages> kStageNames = {
    "hash", "read", "decode", "solve", "integrate", "features", "maps", "store"};

// Wall and thread-CPU milliseconds per stage (summed over samples in a job summary).
struct StageTimes {
  std::array<double, kNumStages> wall_ms{};
  std::array<double, kNumStages> cpu_ms{};

  void Add(Stage stage, double wall, double cpu) {
    wall_ms[static_cast<int>(stage)] += wall;
    cpu_ms[static_cast<int>(stage)] += cpu;
  }
  void Add(Stage stage, const StageClock& clock) { Add(stage, clock.wall_ms(), clock.cpu_ms()); }
  double wall(Stage stage) const { return wall_ms[static_cast<int>(stage)]; }
  double cpu(Stage stage) const { return cpu_ms[static_cast<int>(stage)]; }
  StageTimes& operator+=(const StageTimes& o) {
    for (int i = 0; i < kNumStages; ++i) wall_ms[i] += o.wall_ms[i], cpu_ms[i] += o.cpu_ms[i];
    return *this;
  }
};

enum class WorkStatus : int32_t {
  kIndexed = 0,   // records built; the writer commits them
  kSkipped = 1,   // content hash already indexed
  kFailed = 2,    // stage + cause say why
  kDeferred = 3,  // above --mpi-fft-threshold: reconstructed later by all ranks together
};

// What a rank returns for one catalogue entry; travels to rank 0 as bytes over MPI.
struct WorkResult {
  int64_t index = -1;  // into io::Catalogue::entries
  WorkStatus status = WorkStatus::kFailed;
  std::string stage;
  std::string cause;
  std::string content_hash;
  int64_t pixels = 0;
  int rank = 0;
  StageTimes times;
  std::string records;  // store::SampleRecords::Serialize() when indexed on the batch path

  std::string Serialize() const;
  static WorkResult Parse(std::string_view bytes);  // throws std::runtime_error
};

// What a rank sends rank 0 for one chunk of the catalogue: each sample's result and, on the SST
// write path, the SST batches (store/sst_batch.h) that hold the indexed samples' records.
struct WorkMessage {
  std::vector<WorkResult> results;
  std::vector<store::SstBatch> batches;
  // Set when this rank could not write its SST files (the store's disk: full, a file size limit,
  // read-only, an I/O error): the job stops with it, as for a failed write on rank 0.
  std::string store_fault;

  std::string Serialize() const;
  static WorkMessage Parse(std::string_view bytes);  // throws std::runtime_error
};

}  // namespace textile::index
