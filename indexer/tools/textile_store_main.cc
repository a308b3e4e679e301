// textile-store: the feature store's own tool (docs/indexing.md).
//   textile-store export --db DIR --out DIR [--id ID]...   surface files as textile-reconstruct
//   textile-store stats --db DIR                           samples, errors, bytes per family/table
//   textile-store verify --db DIR                          every record complete and decodable
//   textile-store learn-fusion --db DIR                    the catalogue's own default ranking
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "indexer/core/progress_reporter.h"
#include "indexer/core/timing.h"
#include "indexer/io/surface_io.h"
#include "indexer/store/feature_store.h"
#include "indexer/store/schema.h"
#include "indexer/store/surface_records.h"
#include "indexer/tools/learn_fusion_command.h"

namespace fs = std::filesystem;
using namespace textile;

namespace {

constexpr int kExitOk = 0, kExitProblems = 1, kExitFatal = 2;

std::unique_ptr<store::FeatureStore> OpenReadOnly(const std::string& db) {
  if (!fs::is_directory(db)) throw store::StoreError("feature store " + db + ": no such directory");
  store::StoreOptions options;
  options.read_only = true;  // no LOCK: works beside a running textile-index (as of open time)
  options.create_if_missing = false;
  return store::FeatureStore::Open(db, options);
}

// ---- export -------------------------------------------------------------------------------------

int Export(const std::string& db, const fs::path& out, std::vector<std::string> ids) {
  const auto store = OpenReadOnly(db);
  if (ids.empty())
    for (const auto& meta : store->ListSamples()) ids.push_back(meta.id());
  int failed = 0;
  const auto start = SteadyClock::now();
  ProgressReporter progress("textile-store export", static_cast<int64_t>(ids.size()));
  for (const std::string& id : ids) {
    bool ok = true;
    try {
      io::WriteSurface(store::LoadSurface(*store, id), out / id);
    } catch (const std::exception& e) {
      ok = false;
      ++failed;
      std::fprintf(stderr, "textile-store: error: %s\n", e.what());
    }
    progress.Add(!ok);
    progress.MaybePrint();
  }
  if (ids.size() > 1) progress.PrintNow();
  std::printf("textile-store: exported %zu of %zu samples to %s in %.1f s, %d failed\n",
              ids.size() - failed, ids.size(), out.c_str(), MsSince(start) / 1000, failed);
  return failed ? kExitProblems : kExitOk;
}

// ---- stats --------------------------------------------------------------------------------------

struct Tally {
  int64_t records = 0, bytes = 0;
  void Add(std::string_view key, std::string_view value) {
    ++records;
    bytes += static_cast<int64_t>(key.size() + value.size());
  }
};

// "method/data/id" -> "method/data"
std::string FeatureTable(std::string_view key) {
  return std::string(key.substr(0, key.find('/', key.find('/') + 1)));
}

int Stats(const std::string& db, bool json_out) {
  const auto store = OpenReadOnly(db);
  nlohmann::json j;
  j["db"] = db;
  j["schema"] = *store->GetRaw("default", std::string(store::kSchemaKey));
  int64_t samples = 0, with_geometry = 0;
  for (const auto& meta : store->ListSamples()) {
    ++samples;
    with_geometry += meta.has_geometry();
  }
  j["samples"] = samples;
  j["samples_with_geometry"] = with_geometry;
  std::map<std::string, int64_t> errors_by_stage;
  for (const auto& e : store->ListErrors()) ++errors_by_stage[e.stage.empty() ? "?" : e.stage];
  int64_t errors = 0;
  for (const auto& [stage, n] : errors_by_stage) errors += n;
  j["errors"] = errors;
  j["errors_by_stage"] = errors_by_stage;
  if (auto last = store->GetJob("last")) j["last_job"] = *last;

  std::map<std::string, Tally> map_kinds, feature_tables;
  nlohmann::json cfs = nlohmann::json::object();
  for (std::string_view cf : {std::string_view("default"), store::kSamplesCf, store::kMapsCf,
                              store::kFeaturesCf, store::kJobsCf, store::kErrorsCf}) {
    Tally tally;
    store->ForEach(cf, [&](std::string_view key, std::string_view value) {
      tally.Add(key, value);
      if (cf == store::kMapsCf) map_kinds[std::string(key.substr(key.rfind('/') + 1))].Add(key, value);
      if (cf == store::kFeaturesCf) feature_tables[FeatureTable(key)].Add(key, value);
    });
    cfs[std::string(cf)] = {{"records", tally.records}, {"key_value_bytes", tally.bytes},
                            {"sst_bytes", store->SstBytes(cf)}};
  }
  j["column_families"] = cfs;
  const auto per_sample = [&](const Tally& t) { return samples ? double(t.bytes) / samples : 0.0; };
  for (const auto& [kind, t] : map_kinds)
    j["maps"][kind] = {{"records", t.records}, {"bytes", t.bytes}, {"bytes_per_sample", per_sample(t)}};
  for (const auto& [table, t] : feature_tables)
    j["feature_tables"][table] = {{"vectors", t.records}, {"bytes", t.bytes}};
  j["disk_bytes"] = store->DiskBytes();
  if (json_out) {
    std::printf("%s\n", j.dump(2).c_str());
    return kExitOk;
  }
  std::printf("store %s: %s\n", db.c_str(), j["schema"].get<std::string>().c_str());
  std::printf("samples %lld (%lld with geometry), errors %lld", static_cast<long long>(samples),
              static_cast<long long>(with_geometry), static_cast<long long>(errors));
  for (const auto& [stage, n] : errors_by_stage) std::printf(" %s:%lld", stage.c_str(), static_cast<long long>(n));
  std::printf("\ndisk %llu bytes\n\n%-14s %10s %16s %14s\n",
              static_cast<unsigned long long>(store->DiskBytes()), "column family", "records",
              "key+value bytes", "sst bytes");
  for (const auto& [cf, v] : cfs.items())
    std::printf("%-14s %10lld %16lld %14llu\n", cf.c_str(), v["records"].get<long long>(),
                v["key_value_bytes"].get<long long>(), v["sst_bytes"].get<unsigned long long>());
  std::printf("\n%-22s %10s %14s %16s\n", "map kind", "records", "bytes", "bytes/sample");
  for (const auto& [kind, t] : map_kinds)
    std::printf("%-22s %10lld %14lld %16.0f\n", kind.c_str(), static_cast<long long>(t.records),
                static_cast<long long>(t.bytes), per_sample(t));
  std::printf("\n%-22s %10s %14s\n", "feature table", "vectors", "bytes");
  for (const auto& [table, t] : feature_tables)
    std::printf("%-22s %10lld %14lld\n", table.c_str(), static_cast<long long>(t.records),
                static_cast<long long>(t.bytes));
  return kExitOk;
}

// ---- verify -------------------------------------------------------------------------------------

class Verifier {
 public:
  explicit Verifier(const store::FeatureStore& store) : store_(store) {}

  int Run() {
    store_.ForEach(store::kSamplesCf, [&](std::string_view key, std::string_view value) {
      const std::string id(key);
      proto::SampleMeta meta;
      if (!meta.ParseFromArray(value.data(), static_cast<int>(value.size())))
        return Problem(id, "SampleMeta does not parse");
      if (meta.id() != id) return Problem(id, "SampleMeta names id '" + meta.id() + "'");
      if (meta.width() <= 0 || meta.height() <= 0) return Problem(id, "SampleMeta has no size");
      std::set<std::string> kinds;
      for (const auto& k : meta.map_keys()) {
        owner_[k] = id;
        kinds.insert(k.substr(k.rfind('/') + 1));
      }
      for (const auto& k : meta.feature_keys()) owner_[k] = id;
      for (const auto& kind : store::GpuMapKinds())
        if (!kinds.count(kind)) Problem(id, "no '" + kind + "' map");
      // The float maps and mask: all (exportable) or none (--no-float-maps, older stores).
      std::vector<std::string> present, absent;
      for (const auto& kind : store::SourceMapKinds(meta.has_geometry()))
        (kinds.count(kind) ? present : absent).push_back(kind);
      if (present.empty()) ++without_float_maps_;
      for (const auto& kind : present.empty() ? std::vector<std::string>() : absent)
        Problem(id, "no '" + kind + "' map (the other float maps are stored)");
      if (meta.feature_keys().empty()) Problem(id, "no feature vectors");
      metas_[id] = std::move(meta);
    });
    CheckRecords<proto::Map>(store::kMapsCf, "map", &maps_, [&](const std::string& id,
                                                               const std::string& k,
                                                               const proto::Map& map) {
      if (store::MapKey(id, map.kind()) != k)
        return Problem(id, "map record '" + k + "' holds kind '" + map.kind() + "'");
      try {
        store::DecodeSampleMap(metas_.at(id), map);
      } catch (const std::exception& e) {
        Problem(id, "map record '" + k + "': " + e.what());
      }
    });
    CheckRecords<proto::FeatureVector>(store::kFeaturesCf, "feature", &features_, [&](
        const std::string& id, const std::string& k, const proto::FeatureVector& f) {
      if (store::FeatureKey(f.method(), f.data(), f.sample_id()) != k)
        return Problem(id, "feature record '" + k + "' holds " + f.method() + "/" + f.data() +
                               " of sample '" + f.sample_id() + "'");
      if (f.values().empty()) return Problem(id, "feature record '" + k + "' is empty");
      for (float v : f.values())
        if (!std::isfinite(v)) return Problem(id, "feature record '" + k + "' holds " + std::to_string(v));
      for (const auto& part : f.parts())
        if (part.offset() < 0 || part.size() <= 0 || part.offset() + part.size() > f.values_size())
          return Problem(id, "feature record '" + k + "': part " + part.method() + " outside the vector");
    });
    for (const auto& [k, id] : owner_)
      if (!seen_.count(k)) Problem(id, "record '" + k + "' is missing");

    if (problems_.empty()) {
      std::printf("verify: OK: %s, %zu samples, %lld map and %lld feature records decode\n",
                  store_.GetRaw("default", std::string(store::kSchemaKey))->c_str(), metas_.size(),
                  static_cast<long long>(maps_), static_cast<long long>(features_));
      if (without_float_maps_)
        std::printf("verify: note: %zu samples have no float maps (textile-index --no-float-maps "
                    "or an older store): textile-store export refuses them\n",
                    without_float_maps_);
      return kExitOk;
    }
    for (const auto& line : problems_) std::printf("verify: %s\n", line.c_str());
    std::printf("verify: FAILED: %zu problems in %zu samples (%zu orphan records)\n", problems_.size(),
                bad_samples_.size(), orphans_);
    return kExitProblems;
  }

 private:
  // Every record of `cf`: one owned by no sample is an orphan; an owned one must parse as a
  // Message and pass check(sample id, key, message).
  template <typename Message, typename Check>
  void CheckRecords(std::string_view cf, const char* what, int64_t* count, const Check& check) {
    store_.ForEach(cf, [&](std::string_view key, std::string_view value) {
      const std::string k(key);
      const auto it = owner_.find(k);
      if (it == owner_.end()) return Orphan(cf, k);
      seen_.insert(k);
      ++*count;
      Message message;
      if (!message.ParseFromArray(value.data(), static_cast<int>(value.size())))
        return Problem(it->second, std::string(what) + " record '" + k + "' does not parse");
      check(it->second, k, message);
    });
  }
  void Problem(const std::string& id, const std::string& what) {
    bad_samples_.insert(id);
    problems_.push_back("sample '" + id + "': " + what);
  }
  void Orphan(std::string_view cf, const std::string& key) {
    ++orphans_;
    problems_.push_back(std::string(cf) + " record '" + key + "' belongs to no sample");
  }

  const store::FeatureStore& store_;
  std::map<std::string, proto::SampleMeta> metas_;
  std::map<std::string, std::string> owner_;  // map or feature key -> sample id
  std::set<std::string> seen_;
  std::vector<std::string> problems_;
  std::set<std::string> bad_samples_;
  size_t orphans_ = 0, without_float_maps_ = 0;
  int64_t maps_ = 0, features_ = 0;
};

int Verify(const std::string& db) {
  if (!fs::is_directory(db)) throw store::StoreError("feature store " + db + ": no such directory");
  std::unique_ptr<store::FeatureStore> store;
  try {
    store = OpenReadOnly(db);
  } catch (const store::StoreError& e) {  // wrong schema, not a store, corrupt: the verdict
    std::printf("verify: FAILED: %s\n", e.what());
    return kExitProblems;
  }
  return Verifier(*store).Run();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"textile-store: export, inspect and check a textile feature store (RocksDB).\n"
               "Exit status: 0 ok, 1 some samples failed / problems found, 2 fatal."};
  app.require_subcommand(1);
  std::string db, out;
  std::vector<std::string> ids;
  bool json = false;

  auto* export_cmd = app.add_subcommand(
      "export", "write samples' surface files (npy, PNG maps, mask.png, maps.json) exactly as "
                "textile-reconstruct does, each into OUT/<id>/");
  export_cmd->add_option("--db", db, "feature store directory")->required();
  export_cmd->add_option("--out", out, "output directory")->required();
  export_cmd->add_option("--id", ids, "sample(s) to export (default: every sample)");

  auto* stats_cmd = app.add_subcommand(
      "stats", "samples, errors, records and bytes per column family, map kind and feature table");
  stats_cmd->add_option("--db", db, "feature store directory")->required();
  stats_cmd->add_flag("--json", json, "print JSON");

  auto* verify_cmd = app.add_subcommand(
      "verify", "check the schema and that every sample's records are complete and decode; exit 1 "
                "naming each sample or record that is not");
  verify_cmd->add_option("--db", db, "feature store directory")->required();

  LearnFusionFlags learn;
  auto* learn_cmd = app.add_subcommand(
      "learn-fusion",
      "fit the default fused ranking on the catalogue's labelled samples (the manifest's \"class\"), "
      "cross-validated; store it unless it scores below the generic default (exit 1)");
  learn_cmd->add_option("--db", learn.db, "feature store directory")->required();
  learn_cmd->add_option("--folds", learn.options.folds, "cross-validation folds")
      ->capture_default_str();
  learn_cmd->add_option("--max-units", learn.options.max_units, "weight units the fit may spend")
      ->capture_default_str();
  learn_cmd->add_option("--min-gain", learn.options.min_gain, "mAP a unit of weight must add")
      ->capture_default_str();
  learn_cmd->add_option("--max-samples", learn.options.max_samples,
                        "labelled samples used at most (every k-th beyond)")
      ->capture_default_str();
  learn_cmd->add_option("--threads", learn.options.threads, "threads for the distance matrices")
      ->capture_default_str();
  learn_cmd->add_flag("--dry-run", learn.dry_run, "fit and score, store nothing");
  learn_cmd->add_flag("--reset", learn.reset, "remove the stored ranking (the generic default again)");
  learn_cmd->add_flag("--json", learn.json, "print JSON");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitFatal;
  }
  try {
    if (export_cmd->parsed()) return Export(db, out, ids);
    if (stats_cmd->parsed()) return Stats(db, json);
    if (learn_cmd->parsed()) return LearnFusionCommand(learn);
    return Verify(db);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "textile-store: error: %s\n", e.what());
    return kExitFatal;
  }
}
