#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "indexer/features/feature_vector.h"
#include "query/tables/table_layout.h"

// The benchmark catalogue of textile-query-bench: any number of samples whose vectors come from
// real features (textile-features output of real or synthetic captures), each a randomly chosen
// base sample turned by a random angle (a fractional circular shift along every orientation
// axis: linear interpolation between bins, as a rotation between orientation samples moves
// energy) plus Gaussian noise per element calibrated on the base set's own spread: with
// `noise` 1, two copies of one base are as far apart as two captures of one real textile (the
// median offset-invariant distance between a class's first two samples).
namespace textile::query::bench {

struct BaseCatalogue {
  std::vector<TableKey> tables;
  std::vector<std::string> ids;
  std::vector<std::string> classes;
  std::vector<std::map<TableKey, features::FeatureVector>> vectors;  // per base sample
  std::map<TableKey, double> sigma;    // per-element noise
  std::map<TableKey, double> within;   // median distance of a class's first two samples
  std::map<TableKey, double> between;  // median distance of samples of different classes
};

// Reads textile-features JSON Lines (every sample must have every table) and the manifest
// naming their classes.
BaseCatalogue LoadBase(const std::filesystem::path& features_jsonl,
                       const std::filesystem::path& manifest, const std::vector<TableKey>& tables,
                       double noise);

struct GeneratedSample {
  int base = 0;
  double rotation_deg = 0;
  std::map<TableKey, std::vector<float>> values;
};
// Sample `index` of the catalogue drawn with `seed` (deterministic, any order).
GeneratedSample Generate(const BaseCatalogue& base, uint64_t seed, uint64_t index);
// v turned by deg: every axis part shifted by deg / degrees_per_bin bins.
std::vector<float> Rotate(const features::FeatureVector& v, double deg);

std::string BenchId(uint64_t index);  // "b0000042": ids sort as numbers

// Writes n generated samples into a new store: SstFileWriter files per table (keys in order)
// and for the samples, ingested in one step (RocksDB IngestExternalFile). progress(done, n).
void WriteStore(const BaseCatalogue& base, const std::filesystem::path& db, uint64_t n,
                uint64_t seed, int threads,
                const std::function<void(uint64_t, uint64_t)>& progress = {});

}  // namespace textile::query::bench
