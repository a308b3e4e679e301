#include "indexer/tools/learn_fusion_command.h"

#include <cstdio>
#include <filesystem>
#include <set>

#include <nlohmann/json.hpp>

#include "indexer/store/feature_store.h"
#include "indexer/store/schema.h"
#include "query/search/fusion.h"

namespace textile {
namespace {

constexpr int kExitOk = 0, kExitRefused = 1;

std::unique_ptr<store::FeatureStore> OpenStore(const std::string& db, bool read_only) {
  if (!std::filesystem::is_directory(db))
    throw store::StoreError("feature store " + db + ": no such directory");
  store::StoreOptions options;
  options.create_if_missing = false;
  options.read_only = read_only;
  return store::FeatureStore::Open(db, options);
}

void PrintJson(const query::CatalogueRanking& r, const std::vector<std::string>& folds,
               bool stored) {
  nlohmann::json j = nlohmann::json::parse(query::ToJson(r));
  j["folds_detail"] = folds;
  j["stored"] = stored;
  std::printf("%s\n", j.dump(2).c_str());
}

}  // namespace

int LearnFusionCommand(const LearnFusionFlags& flags) {
  flags.options.Check();
  if (flags.reset) {
    OpenStore(flags.db, false)->DeleteSetting(std::string(store::kRankingKey));
    std::printf("learn-fusion: %s ranks with the generic default again\n", flags.db.c_str());
    return kExitOk;
  }
  const auto store = OpenStore(flags.db, flags.dry_run);
  // The tables a default query service loads: the stored ones and the transformed tables of the
  // generic defaults; the fit may use any of them, so the service can rank with it.
  std::vector<query::TableKey> stored;
  std::vector<std::string> stored_names;
  for (const auto& [method, data] : store->ListFeatureTables()) {
    stored.push_back({method, data});
    stored_names.push_back(method + "/" + data);
  }
  std::vector<std::string> pool;
  for (const query::TableKey& key : query::DefaultTables(stored)) pool.push_back(key.ToString());
  const eval::LabelledSet set = eval::CatalogueSet(*store, stored_names, flags.options.max_samples);
  std::fprintf(stderr, "learn-fusion: %zu labelled samples in %zu classes, %zu tables%s\n",
               set.items.size(), set.classes.size(), pool.size(),
               set.errors.empty() ? "" : (", " + std::to_string(set.errors.size()) + " left out").c_str());
  const eval::DistanceMatrices m = eval::ComputeMatrices(
      set, /*with_transforms=*/true, std::set<std::string>(pool.begin(), pool.end()),
      flags.options.threads, "textile-store learn-fusion");
  const auto generic = query::DefaultFusion(query::DataTypesOf(stored));
  const eval::FusionLearningReport report = eval::LearnFusion(
      set, m, pool, generic, flags.options,
      [](const std::string& line) { std::fprintf(stderr, "learn-fusion: %s\n", line.c_str()); });
  const query::CatalogueRanking& r = report.ranking;
  const bool better = r.cv_map >= r.generic_cv_map;
  const bool store_it = better && !flags.dry_run;
  if (store_it) store->PutSetting(std::string(store::kRankingKey), query::ToJson(r));
  if (flags.json) {
    PrintJson(r, report.lines, store_it);
  } else {
    std::printf("learned: %s\n", query::ToString(r.entries).c_str());
    std::printf("cross-validated (%d folds, %d samples): mAP %.4f P@1 %.4f; generic default %s: "
                "mAP %.4f P@1 %.4f\n",
                r.folds, r.samples, r.cv_map, r.cv_p_at_1, query::ToString(generic).c_str(),
                r.generic_cv_map, r.generic_cv_p_at_1);
    if (store_it)
      std::printf("stored: the query service ranks %s's default searches with it\n", flags.db.c_str());
    else if (!better)
      std::printf("refused: the fit's cross-validated mAP %.4f is below the generic default's "
                  "%.4f; the store is unchanged\n", r.cv_map, r.generic_cv_map);
    else
      std::printf("dry run: not stored\n");
  }
  return better ? kExitOk : kExitRefused;
}

}  // namespace textile
