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

// One sample's records as the store's key/value pairs (schema.h), the same bytes whichever way
// they are written (FeatureStore::Commit's WriteBatch or an SstBatchWriter's files): the maps and
// features column families' rows in record order, and the SampleMeta with its map_keys and
// feature_keys filled from them.
struct SampleRows {
  std::string id;
  std::vector<std::pair<std::string, std::string>> maps;      // MapKey(id, kind) -> Map
  std::vector<std::pair<std::string, std::string>> features;  // FeatureKey(...) -> FeatureVector
  proto::SampleMeta meta;
};
SampleRows ToRows(SampleRecords records);  // throws std::invalid_argument without a sample id

}  // namespace textile::store
