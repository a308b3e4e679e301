#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "query/service/search_engine.h"
#include "query/service/serving_catalogue.h"

namespace textile::query {

// Single-process serving: the whole catalogue in this process, searches on the caller's thread
// (the service's pool), a follower thread that catches up with the store every
// catch_up_interval_s and publishes the new snapshot.
class LocalEngine : public SearchEngine {
 public:
  // Loads the catalogue (blocking).
  LocalEngine(ServingOptions options, double catch_up_interval_s,
              std::function<void(const std::string&)> log = {});
  ~LocalEngine() override;

  void Run(SearchPlan plan, std::shared_ptr<const StopToken> stop,
           std::function<void(SearchOutcome)> done) override;
  std::shared_ptr<const CatalogueInfo> Info() const override;
  std::optional<proto::SampleMeta> GetSample(const std::string& id) const override;
  void ForEachSample(const std::function<void(const proto::SampleMeta&)>& fn) const override;
  void Stop() override;

  // One catch-up now (the follower thread's step); returns whether a new snapshot was published.
  bool CatchUpOnce();

 private:
  // rows_changed false: the current snapshot's rows at a later store sequence (scales kept).
  void Publish(std::shared_ptr<Snapshot> snapshot, bool rows_changed = true);
  void Follow();

  ServingCatalogue catalogue_;
  double interval_s_;
  std::function<void(const std::string&)> log_;
  mutable std::mutex mutex_;
  std::shared_ptr<const CatalogueInfo> info_;
  std::mutex catch_up_mutex_;  // one catch-up at a time
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread follower_;
};

}  // namespace textile::query
