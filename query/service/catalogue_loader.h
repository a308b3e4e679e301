#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "indexer/store/feature_store.h"
#include "query/tables/snapshot.h"

namespace textile::query {

struct CatalogueOptions {
  // Tables to load, transformed ones included ("ring/albedo~centred"); empty: every table the
  // store holds and the transformed tables of the default fused rankings (DefaultTables).
  std::vector<TableKey> tables;
  int shard = 0;                 // this process holds the samples with ShardOf(id) == shard
  int shards = 1;
  SegmentOptions segment;
  // Segments beyond this are merged (the smallest adjacent pair first), so a long-running
  // service that catches up often keeps few, large segments.
  int max_segments = 6;
  int threads = 2;  // tables read in parallel on a full load
  std::function<void(const std::string&)> log;  // warnings and progress; may be empty
};

// Turns the feature store into snapshots: a full load, then, after each catch-up with the
// writer, the change (samples added, re-indexed or deleted, found by comparing every sample's
// content hash and index time with what it loaded) as a new small segment plus hidden slots,
// sharing everything unchanged with the previous snapshot. Only one thread may use it, and
// the store must not catch up while it runs, so one call sees one state of the store.
class CatalogueLoader {
 public:
  CatalogueLoader(const store::FeatureStore& store, CatalogueOptions options);

  // The snapshot of the store's current state (without scales: the caller sets them); `current`
  // null: a full load. *changed: whether any sample of this shard changed.
  std::shared_ptr<Snapshot> Update(const std::shared_ptr<const Snapshot>& current,
                                   bool* changed = nullptr);

 private:
  std::shared_ptr<Snapshot> FullLoad();
  // The tables loaded from one store table (its own, transformed ones).
  std::vector<TableKey> KeysFrom(const TableKey& store_table) const;
  void Log(const std::string& line) const;

  const store::FeatureStore& store_;
  CatalogueOptions options_;
  std::unordered_map<std::string, uint64_t> versions_;  // this shard's samples as loaded
};

}  // namespace textile::query
