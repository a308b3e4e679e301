#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "proto/textile.pb.h"
#include "query/search/search_plan.h"

namespace textile::query {

struct SearchOutcome {
  std::optional<SearchError> error;  // none: the search ran and hits are its matches
  SearchPlan plan;  // as run: default fusion restricted, scales set
  std::vector<Hit> hits;
  SearchCounters counters;
  uint64_t snapshot = 0;
  double search_ms = 0;
};

// Where searches run: in this process (LocalEngine) or across MPI ranks (MpiEngine). The gRPC
// service only plans requests and hands them here.
class SearchEngine {
 public:
  virtual ~SearchEngine() = default;
  // Runs a planned search and calls done exactly once, maybe on another thread. Called from the
  // service's worker pool.
  virtual void Run(SearchPlan plan, std::shared_ptr<const StopToken> stop,
                   std::function<void(SearchOutcome)> done) = 0;
  virtual std::shared_ptr<const CatalogueInfo> Info() const = 0;
  // A stored sample's metadata (from the store).
  virtual std::optional<proto::SampleMeta> GetSample(const std::string& id) const = 0;
  // Every stored sample's metadata in id order (from the store).
  virtual void ForEachSample(const std::function<void(const proto::SampleMeta&)>& fn) const = 0;
  // Stops following the store and any coordination; searches in flight complete first.
  virtual void Stop() = 0;
};

// One search on one snapshot: resolve a stored query, then SearchResolved.
SearchOutcome RunOnSnapshot(const Snapshot& snapshot, SearchPlan plan, const StopToken* stop);
// With the query's vectors known: restrict the ranking (FinishPlan), set the snapshot's scales,
// search. A table this snapshot lacks means no matches here (an MPI shard may hold none of a
// table's rows; the service checked the table exists).
SearchOutcome SearchResolved(const Snapshot& snapshot, SearchPlan plan, const StopToken* stop);

}  // namespace textile::query
