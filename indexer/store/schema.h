#pragma once

#include <array>
#include <string>
#include <string_view>

namespace textile::store {

// The feature store's on-disk schema (docs/formats.md, "The feature store"). Bump kSchemaVersion on
// any change a reader of the previous version would misread; FeatureStore::Open refuses others.
// Version 2: content hashes are XXH3 over the bytes the reader decodes ("xxh3:" + 16 hex digits;
// version 1: "fnv1a64:", byte-wise FNV-1a); maps may be RAW_RGBA8 as well as PNG. A version-1
// store is read as it is and upgraded by its next writer, which re-indexes every sample (its
// hashes cannot match).
inline constexpr int kSchemaVersion = 2;
inline constexpr int kOldestSchemaVersion = 1;
inline constexpr std::string_view kSchemaFormat = "textile-store";
inline constexpr std::string_view kSchemaKey = "schema";  // in the default column family
// The catalogue's own default ranking (JSON, query/ranking/catalogue_ranking.h), written by
// `textile-store learn-fusion`, in the default column family; absent: the generic default.
inline constexpr std::string_view kRankingKey = "ranking/default";

// Column families. Keys are plain UTF-8 so RocksDB's `ldb` prints them readably.
inline constexpr std::string_view kSamplesCf = "samples";    // id -> proto SampleMeta
inline constexpr std::string_view kMapsCf = "maps";          // id/kind -> proto Map
inline constexpr std::string_view kFeaturesCf = "features";  // method/data/id -> FeatureVector
inline constexpr std::string_view kJobsCf = "jobs";          // job id -> JSON job state
inline constexpr std::string_view kErrorsCf = "errors";      // sample/id | manifest/line -> JSON

inline constexpr std::array<std::string_view, 5> kColumnFamilies = {
    kSamplesCf, kMapsCf, kFeaturesCf, kJobsCf, kErrorsCf};

// features: one (method, data) table is the prefix "method/data/"; neither part contains '/'.
inline std::string FeaturePrefix(std::string_view method, std::string_view data) {
  return std::string(method) + "/" + std::string(data) + "/";
}
inline std::string FeatureKey(std::string_view method, std::string_view data,
                              std::string_view sample_id) {
  return FeaturePrefix(method, data) + std::string(sample_id);
}
inline std::string MapKey(std::string_view sample_id, std::string_view kind) {
  return std::string(sample_id) + "/" + std::string(kind);
}
inline std::string SampleErrorKey(std::string_view sample_id) {
  return "sample/" + std::string(sample_id);
}
inline constexpr std::string_view kManifestErrorPrefix = "manifest/";
// Zero-padded so ldb lists manifest errors in line order.
inline std::string ManifestErrorKey(int line) {
  std::string digits = std::to_string(line);
  return std::string(kManifestErrorPrefix) + std::string(digits.size() < 8 ? 8 - digits.size() : 0, '0') +
         digits;
}

}  // namespace textile::store
