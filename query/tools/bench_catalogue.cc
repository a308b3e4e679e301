#include "query/tools/bench_catalogue.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>
#include <rocksdb/env.h>
#include <rocksdb/options.h>
#include <rocksdb/sst_file_writer.h>

#include "indexer/features/distance.h"
#include "indexer/features/feature_json.h"
#include "indexer/features/feature_proto.h"
#include "indexer/io/catalogue.h"
#include "indexer/store/feature_store.h"
#include "indexer/store/schema.h"

namespace textile::query::bench {
namespace fs = std::filesystem;
namespace {

uint64_t Mix(uint64_t x) {  // splitmix64
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

void Check(const rocksdb::Status& status, const std::string& what) {
  if (!status.ok()) throw std::runtime_error(what + ": " + status.ToString());
}

}  // namespace

std::string BenchId(uint64_t index) {
  char id[32];
  std::snprintf(id, sizeof(id), "b%07llu", (unsigned long long)index);
  return id;
}

BaseCatalogue LoadBase(const fs::path& features_jsonl, const fs::path& manifest,
                       const std::vector<TableKey>& tables, double noise) {
  BaseCatalogue base;
  base.tables = tables;
  std::map<std::string, std::string> class_of;
  for (const auto& e : io::ReadCatalogue(manifest).entries) class_of[e.id] = e.class_name;
  std::map<std::string, size_t> index_of;
  std::ifstream in(features_jsonl);
  if (!in) throw std::runtime_error("cannot read " + features_jsonl.string());
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const auto j = nlohmann::json::parse(line);
    const TableKey key{j.at("method").get<std::string>(), j.at("data").get<std::string>()};
    if (std::find(tables.begin(), tables.end(), key) == tables.end()) continue;
    features::FeatureVector v = features::FromJson(j);
    auto [it, added] = index_of.emplace(v.id, base.ids.size());
    if (added) {
      base.ids.push_back(v.id);
      base.classes.push_back(class_of.count(v.id) ? class_of[v.id] : v.id);
      base.vectors.emplace_back();
    }
    base.vectors[it->second][key] = std::move(v);
  }
  // Keep the samples that have every table.
  for (size_t i = base.ids.size(); i-- > 0;)
    if (base.vectors[i].size() != tables.size()) {
      base.ids.erase(base.ids.begin() + i);
      base.classes.erase(base.classes.begin() + i);
      base.vectors.erase(base.vectors.begin() + i);
    }
  if (base.ids.empty()) throw std::runtime_error("no base sample has every table");
  // Noise per table: the median distance between the first two samples of each class.
  for (const TableKey& key : tables) {
    std::map<std::string, size_t> first;
    std::vector<double> within;
    for (size_t i = 0; i < base.ids.size(); ++i) {
      auto [it, added] = first.emplace(base.classes[i], i);
      if (!added && it->second != SIZE_MAX) {
        within.push_back(features::OffsetInvariantDistance(base.vectors[i].at(key),
                                                           base.vectors[it->second].at(key))
                             .distance);
        it->second = SIZE_MAX;
      }
    }
    double median = 0;
    if (!within.empty()) {
      std::nth_element(within.begin(), within.begin() + within.size() / 2, within.end());
      median = within[within.size() / 2];
    }
    const size_t dims = base.vectors[0].at(key).values.size();
    base.sigma[key] = noise * median / std::sqrt(2.0 * dims);
    base.within[key] = median;
    std::vector<double> between;
    std::mt19937_64 rng(17);
    while (between.size() < 1000 && base.ids.size() > 1) {
      const size_t i = rng() % base.ids.size(), j = rng() % base.ids.size();
      if (base.classes[i] == base.classes[j]) continue;
      between.push_back(
          features::OffsetInvariantDistance(base.vectors[i].at(key), base.vectors[j].at(key)).distance);
    }
    if (!between.empty()) {
      std::nth_element(between.begin(), between.begin() + between.size() / 2, between.end());
      base.between[key] = between[between.size() / 2];
    }
  }
  return base;
}

std::vector<float> Rotate(const features::FeatureVector& v, double deg) {
  std::vector<float> out = v.values;
  for (const features::Part& part : v.parts) {
    if (!part.axis) continue;
    const int n = part.axis->length, s = part.axis->stride;
    double shift = std::fmod(deg / part.axis->degrees_per_bin, n);
    if (shift < 0) shift += n;
    const int m = int(std::floor(shift));
    const double f = shift - m;
    const int blocks = part.size / (n * s);
    for (int b = 0; b < blocks; ++b)
      for (int j = 0; j < s; ++j)
        for (int k = 0; k < n; ++k) {
          auto at = [&](int bin) {
            return v.values[part.offset + size_t(b) * n * s + size_t(((bin % n) + n) % n) * s + j];
          };
          out[part.offset + size_t(b) * n * s + size_t(k) * s + j] =
              float((1 - f) * at(k - m) + f * at(k - m - 1));
        }
  }
  return out;
}

GeneratedSample Generate(const BaseCatalogue& base, uint64_t seed, uint64_t index) {
  GeneratedSample g;
  std::mt19937_64 rng(Mix(seed * 0x100000001b3ull ^ Mix(index)));
  g.base = int(rng() % base.ids.size());
  g.rotation_deg = std::uniform_real_distribution<double>(0, 360)(rng);
  for (size_t t = 0; t < base.tables.size(); ++t) {
    const TableKey& key = base.tables[t];
    std::vector<float> v = Rotate(base.vectors[g.base].at(key), g.rotation_deg);
    std::mt19937_64 table_rng(Mix(rng() + t));
    std::normal_distribution<float> noise(0.f, float(base.sigma.at(key)));
    for (float& x : v) x += noise(table_rng);
    g.values[key] = std::move(v);
  }
  return g;
}

void WriteStore(const BaseCatalogue& base, const fs::path& db, uint64_t n, uint64_t seed,
                int threads, const std::function<void(uint64_t, uint64_t)>& progress) {
  if (fs::exists(db)) throw std::runtime_error(db.string() + " exists; the bench writes a new store");
  auto store = store::FeatureStore::Open(db);
  const fs::path staging = db.string() + ".sst";
  fs::create_directories(staging);
  threads = std::max(1, threads);
  const size_t num_tables = base.tables.size();
  // One SST per (thread range, table) and per thread range for the samples.
  std::vector<std::vector<std::string>> feature_files(num_tables);
  std::vector<std::string> sample_files;
  std::atomic<uint64_t> done{0};
  std::mutex mutex;
  std::vector<std::string> errors;
  auto work = [&](int part) {
    const uint64_t begin = n * part / threads, end = n * (part + 1) / threads;
    if (begin == end) return;
    try {
      rocksdb::Options options;
      options.compression = rocksdb::kLZ4Compression;
      std::vector<std::unique_ptr<rocksdb::SstFileWriter>> writers;
      std::vector<std::string> paths;
      for (size_t t = 0; t <= num_tables; ++t) {
        paths.push_back((staging / ("part" + std::to_string(part) + "_" + std::to_string(t) + ".sst")).string());
        writers.push_back(std::make_unique<rocksdb::SstFileWriter>(rocksdb::EnvOptions(), options));
        Check(writers.back()->Open(paths.back()), "open " + paths.back());
      }
      proto::SampleMeta meta;
      for (uint64_t i = begin; i < end; ++i) {
        const std::string id = BenchId(i);
        const GeneratedSample g = Generate(base, seed, i);
        meta.Clear();
        meta.set_id(id);
        meta.set_class_name(base.classes[g.base]);
        meta.set_source_path("bench:" + base.ids[g.base]);
        meta.set_content_hash("bench:" + std::to_string(seed) + ":" + id);
        meta.set_job_id("textile-query-bench");
        for (size_t t = 0; t < num_tables; ++t) {
          const TableKey& key = base.tables[t];
          features::FeatureVector v = base.vectors[g.base].at(key);
          v.values = g.values.at(key);
          const std::string fkey = store::FeatureKey(key.method, key.data, id);
          meta.add_feature_keys(fkey);
          Check(writers[t]->Put(fkey, features::ToProto(v, id).SerializeAsString()), "put");
        }
        Check(writers[num_tables]->Put(id, meta.SerializeAsString()), "put");
        const uint64_t d = ++done;
        if (progress && (d % 20000 == 0 || d == n)) {
          std::lock_guard<std::mutex> lock(mutex);
          progress(d, n);
        }
      }
      for (auto& w : writers) Check(w->Finish(), "finish sst");
      std::lock_guard<std::mutex> lock(mutex);
      for (size_t t = 0; t < num_tables; ++t) feature_files[t].push_back(paths[t]);
      sample_files.push_back(paths[num_tables]);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex);
      errors.push_back(e.what());
    }
  };
  std::vector<std::thread> pool;
  for (int p = 0; p < threads; ++p) pool.emplace_back(work, p);
  for (auto& t : pool) t.join();
  if (!errors.empty()) throw std::runtime_error(errors.front());
  std::vector<std::string> all_features;
  for (auto& files : feature_files) all_features.insert(all_features.end(), files.begin(), files.end());
  store->IngestExternalFiles(store::kFeaturesCf, all_features);
  store->IngestExternalFiles(store::kSamplesCf, sample_files);
  std::error_code ec;
  fs::remove_all(staging, ec);
}

}  // namespace textile::query::bench
