#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "proto/textile.pb.h"

namespace textile::store {

// Every record one sample owns, committed together (one WriteBatch) so a sample is either fully
// indexed or absent: its metadata, GPU maps and feature vectors. Serialisable so a worker rank
// can ship it to the writer rank over MPI.
struct SampleRecords {
  proto::SampleMeta meta;
  std::vector<proto::Map> maps;
  std::vector<proto::FeatureVector> features;

  // Length-prefixed protos: [u32 n_maps][u32 n_features] then (u32 size, bytes) for the meta, each
  // map and each feature vector.
  std::string Serialize() const;
  static SampleRecords Parse(std::string_view bytes);  // throws std::runtime_error if malformed
};

}  // namespace textile::store
