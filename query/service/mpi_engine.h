#pragma once

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

#include <mpi.h>

#include "query/service/search_engine.h"
#include "query/service/serving_catalogue.h"

namespace textile::query {

struct MpiOptions {
  double catch_up_interval_s = 2;  // 0: load once, never follow the store
  int max_batch = 64;              // searches broadcast together
  int threads = 2;                 // searches of a batch run in parallel on each rank

  // Throws std::invalid_argument naming the first bad field.
  void Check() const;
};

class ShardNode;

// The shard coordinator of `mpirun -np N textile-query-server`, on rank 0:
// every rank holds the samples whose id hashes to it (ShardOf); searches queue here and one
// coordinator thread, the only thread that calls MPI, broadcasts them in batches; each rank
// searches its shard and rank 0 merges the top k in HitBefore order, so answers equal a single
// process's. Catching up is a collective step too: the ranks catch up with the store, compare
// sequence numbers, and only when all agree does each build and publish its new snapshot (and
// the fusion scales, computed by every rank from the same rows), so a search sees one
// consistent catalogue across ranks. A stored query sample's vectors come from the rank that
// holds it. MPI must be initialised with at least MPI_THREAD_SERIALIZED.
class MpiEngine : public SearchEngine {
 public:
  // Collective with RunShardWorker on the other ranks: loads every shard (blocking).
  MpiEngine(ServingOptions serving, MPI_Comm comm, MpiOptions options,
            std::function<void(const std::string&)> log = {});
  ~MpiEngine() override;

  void Run(SearchPlan plan, std::shared_ptr<const StopToken> stop,
           std::function<void(SearchOutcome)> done) override;
  std::shared_ptr<const CatalogueInfo> Info() const override;
  std::optional<proto::SampleMeta> GetSample(const std::string& id) const override;
  void ForEachSample(const std::function<void(const proto::SampleMeta&)>& fn) const override;
  // Finishes the queued searches, tells the other ranks to stop, joins the coordinator.
  void Stop() override;

 private:
  struct Job {
    SearchPlan plan;
    std::shared_ptr<const StopToken> stop;
    std::function<void(SearchOutcome)> done;
  };
  void Coordinate();
  bool CatchUp();
  void SearchBatch(std::vector<Job> jobs);

  MPI_Comm comm_;
  std::unique_ptr<ShardNode> node_;
  MpiOptions options_;
  std::function<void(const std::string&)> log_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> jobs_;
  bool stopping_ = false;
  bool stopped_ = false;  // the coordinator has left: Run answers UNAVAILABLE
  std::shared_ptr<const CatalogueInfo> info_;
  std::thread coordinator_;
};

// The other ranks: serve this rank's shard until rank 0 stops (collective with MpiEngine).
void RunShardWorker(ServingOptions serving, MPI_Comm comm, MpiOptions options,
                    std::function<void(const std::string&)> log = {});

}  // namespace textile::query
