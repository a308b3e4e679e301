#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <mpi.h>

#include "proto/query_shard.pb.h"
#include "query/service/search_engine.h"
#include "query/service/serving_catalogue.h"

namespace textile::query {

// What every rank of the MPI engine does for each command: it holds its shard's catalogue (the
// samples whose id hashes to it) and its worker pool, and takes part in the collective steps.
class ShardNode {
 public:
  ShardNode(ServingOptions serving, MPI_Comm comm, int threads,
            std::function<void(const std::string&)> log);

  int rank() const { return rank_; }
  int size() const { return size_; }
  ServingCatalogue& catalogue() { return *catalogue_; }

  // Collective. False when the ranks saw different store sequence numbers (a commit landed
  // between their catch-ups): nothing changes, try again. Rank 0 gets every rank's stats.
  bool CatchUpRound(std::vector<proto::ShardStats>* stats);
  // Collective. Rank 0 gets every rank's reply (and its own finished plans).
  std::vector<proto::ShardReply> SearchRound(const proto::ShardBatch& batch,
                                             std::vector<SearchOutcome>* local);

 private:
  // Stored query samples' vectors from the ranks that hold them; SampleNotFound where none does.
  void ResolveStoredQueries(const Snapshot& snapshot, std::vector<SearchPlan>* plans,
                            std::vector<std::optional<SearchError>>* errors);
  // The fusion scales over every rank's rows (query/search/fusion.h): the same on every rank and
  // the same as a single process's.
  std::map<TableKey, double> GlobalScales(const Snapshot& snapshot);

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::unique_ptr<ServingCatalogue> catalogue_;
  int threads_;  // a round's searches run on this many threads
  std::function<void(const std::string&)> log_;
};

}  // namespace textile::query
