#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "indexer/store/feature_store.h"
#include "indexer/store/schema.h"
#include "query/service/catalogue_loader.h"
#include "query/search/search_plan.h"
#include "query/tables/snapshot.h"

namespace textile::query {

struct ServingOptions {
  std::filesystem::path db;
  // Where the RocksDB secondary instance keeps its files; empty: a fresh directory under the
  // system temp directory, removed on exit.
  std::filesystem::path secondary_dir;
  CatalogueOptions catalogue;
};

// The catalogue one process serves (all of it, or its MPI shard): the store opened as a RocksDB
// secondary instance, the loader, and the current snapshot, which Publish replaces atomically
// (queries keep the one they started with).
class ServingCatalogue {
 public:
  explicit ServingCatalogue(ServingOptions options);  // opens the store (does not load)
  ~ServingCatalogue();

  // Full load (first call) or the change since the last Prepare, as a new snapshot (scales
  // copied from the current one). Must not run concurrently with CatchUp or itself.
  std::shared_ptr<Snapshot> Prepare(bool* changed = nullptr);
  void Publish(std::shared_ptr<const Snapshot> snapshot);
  std::shared_ptr<const Snapshot> Current() const;

  // Replays the writer's commits; returns the store's sequence number afterwards.
  uint64_t CatchUp();
  const store::FeatureStore& store() const { return *store_; }

  // This process's share of CatalogueInfo (tables, samples, memory) from its current snapshot.
  CatalogueInfo LocalInfo() const;
  double load_s() const { return load_s_; }
  int64_t last_catch_up_unix_ms() const { return last_catch_up_unix_ms_; }
  int64_t catch_ups() const { return catch_ups_; }

 private:
  // The store's learned default ranking for `snapshot`; null (logged) when absent or unusable.
  std::shared_ptr<const CatalogueRanking> ReadRanking(const Snapshot& snapshot) const;
  ServingOptions options_;
  std::filesystem::path secondary_dir_;
  bool remove_secondary_ = false;
  std::unique_ptr<store::FeatureStore> store_;
  std::unique_ptr<CatalogueLoader> loader_;
  mutable std::mutex mutex_;
  std::shared_ptr<const Snapshot> current_;
  double load_s_ = 0;
  std::atomic<int64_t> last_catch_up_unix_ms_{0};
  std::atomic<int64_t> catch_ups_{0};
};

// Resident set size of this process (/proc/self/statm).
int64_t ResidentBytes();
int64_t UnixMs();

}  // namespace textile::query
