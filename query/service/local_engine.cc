#include "query/service/local_engine.h"

#include <malloc.h>

#include <chrono>

namespace textile::query {

LocalEngine::LocalEngine(ServingOptions options, double catch_up_interval_s,
                         std::function<void(const std::string&)> log)
    : catalogue_(std::move(options)), interval_s_(catch_up_interval_s), log_(std::move(log)) {
  Publish(catalogue_.Prepare());
  if (interval_s_ > 0) follower_ = std::thread([this] { Follow(); });
}

LocalEngine::~LocalEngine() { Stop(); }

void LocalEngine::Stop() {
  {
    std::lock_guard<std::mutex> lock(wake_mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (follower_.joinable()) follower_.join();
}

void LocalEngine::Publish(std::shared_ptr<Snapshot> snapshot, bool rows_changed) {
  // The same rows give the same scales, which Prepare copied from the current snapshot; drawing
  // them again costs thousands of distances, on every commit of a running writer.
  if (rows_changed) snapshot->scales = ComputeScales(*snapshot);
  catalogue_.Publish(snapshot);
  auto info = std::make_shared<CatalogueInfo>(catalogue_.LocalInfo());
  std::lock_guard<std::mutex> lock(mutex_);
  info_ = std::move(info);
}

bool LocalEngine::CatchUpOnce() {
  std::lock_guard<std::mutex> lock(catch_up_mutex_);
  const uint64_t before = catalogue_.Current()->sequence;
  if (catalogue_.CatchUp() == before) {
    // Nothing new: the same snapshot, only the catch-up's time and count move.
    std::lock_guard<std::mutex> lock(mutex_);
    auto info = std::make_shared<CatalogueInfo>(*info_);
    info->last_catch_up_unix_ms = catalogue_.last_catch_up_unix_ms();
    info->catch_ups = catalogue_.catch_ups();
    info_ = std::move(info);
    return false;
  }
  bool changed = false;
  {
    auto next = catalogue_.Prepare(&changed);
    Publish(next, changed);
    if (changed && log_)
      log_("caught up: sequence " + std::to_string(next->sequence) + ", " +
           std::to_string(next->Samples()) + " samples in " +
           std::to_string(next->segments.size()) + " segments");
  }
  // A catch-up builds the new segment, merges and scales while the old snapshot still serves,
  // then frees the old one (here, or when its last search ends): glibc keeps those pages in
  // its arenas, so without a trim the resident set keeps the high-water mark of every
  // catch-up (docs/operations.md, "Load and soak").
  if (changed) malloc_trim(0);
  return true;
}

void LocalEngine::Follow() {
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(wake_mutex_);
      wake_.wait_for(lock, std::chrono::duration<double>(interval_s_), [&] { return stopping_; });
      if (stopping_) return;
    }
    try {
      CatchUpOnce();
    } catch (const std::exception& e) {
      if (log_) log_(std::string("catch-up failed (serving the previous snapshot): ") + e.what());
    }
  }
}

void LocalEngine::Run(SearchPlan plan, std::shared_ptr<const StopToken> stop,
                      std::function<void(SearchOutcome)> done) {
  const auto snapshot = catalogue_.Current();
  done(RunOnSnapshot(*snapshot, std::move(plan), stop.get()));
}

std::shared_ptr<const CatalogueInfo> LocalEngine::Info() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return info_;
}

std::optional<proto::SampleMeta> LocalEngine::GetSample(const std::string& id) const {
  return catalogue_.store().GetSample(id);
}

void LocalEngine::ForEachSample(const std::function<void(const proto::SampleMeta&)>& fn) const {
  catalogue_.store().ForEachSample(fn);
}

}  // namespace textile::query
