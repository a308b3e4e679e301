#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace textile::index {

// Wall time per pipeline stage, milliseconds (summed over samples in a job summary).
struct StageTimes {
  double hash_ms = 0;       // content hash over the sample's files (resume check)
  double read_ms = 0;       // decoding images and light files
  double solve_ms = 0;      // photometric stereo
  double integrate_ms = 0;  // gradients and integration to a heightmap
  double features_ms = 0;   // feature extraction
  double store_ms = 0;      // GPU maps, serialisation, and the commit on the writer rank

  StageTimes& operator+=(const StageTimes& o) {
    hash_ms += o.hash_ms, read_ms += o.read_ms, solve_ms += o.solve_ms;
    integrate_ms += o.integrate_ms, features_ms += o.features_ms, store_ms += o.store_ms;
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
  std::string records;  // store::SampleRecords::Serialize() when indexed

  std::string Serialize() const;
  static WorkResult Parse(std::string_view bytes);  // throws std::runtime_error
};

}  // namespace textile::index
