#include "query/service/mpi_engine.h"

#include <chrono>
#include <stdexcept>
#include <thread>

#include "indexer/core/check_option.h"
#include "query/service/mpi_collectives.h"
#include "query/service/shard_codec.h"
#include "query/service/shard_node.h"

namespace textile::query {

void MpiOptions::Check() const {
  CheckOption(catch_up_interval_s >= 0, "MpiOptions", "catch_up_interval_s", catch_up_interval_s,
              "0 (never) or more");
  CheckOption(max_batch >= 1, "MpiOptions", "max_batch", max_batch, "at least 1");
  CheckOption(threads >= 1, "MpiOptions", "threads", threads, "at least 1");
}
namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

MpiEngine::MpiEngine(ServingOptions serving, MPI_Comm comm, MpiOptions options,
                     std::function<void(const std::string&)> log)
    : comm_(comm),
      node_(std::make_unique<ShardNode>(std::move(serving), comm, options.threads, log)),
      options_(options), log_(std::move(log)) {
  // The first consistent view: retry until every rank loaded the same store sequence.
  for (int attempt = 0; !CatchUp(); ++attempt) {
    if (log_ && attempt % 20 == 19)
      log_("ranks still disagree on the store's sequence (a writer is committing); retrying");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  coordinator_ = std::thread([this] { Coordinate(); });
}

MpiEngine::~MpiEngine() { Stop(); }

void MpiEngine::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (coordinator_.joinable()) coordinator_.join();
}

bool MpiEngine::CatchUp() {
  BroadcastCommand(comm_, kCatchUp);
  std::vector<proto::ShardStats> stats;
  if (!node_->CatchUpRound(&stats)) return false;
  auto info = std::make_shared<CatalogueInfo>();
  const auto snapshot = node_->catalogue().Current();
  info->sequence = snapshot->sequence;
  info->scales = snapshot->scales;
  info->ranking = snapshot->ranking;
  info->ranks = node_->size();
  info->last_catch_up_unix_ms = node_->catalogue().last_catch_up_unix_ms();
  info->catch_ups = node_->catalogue().catch_ups();
  for (const proto::ShardStats& s : stats) AddShardStats(s, info.get());
  std::lock_guard<std::mutex> lock(mutex_);
  info_ = std::move(info);
  return true;
}

void MpiEngine::Coordinate() {
  auto next_catch_up = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(options_.catch_up_interval_s));
  for (;;) {
    std::vector<Job> batch;
    bool catch_up = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      auto ready = [&] { return stopping_ || !jobs_.empty(); };
      if (options_.catch_up_interval_s > 0)
        wake_.wait_until(lock, next_catch_up, ready);
      else
        wake_.wait(lock, ready);
      if (stopping_ && jobs_.empty()) {
        stopped_ = true;
        break;
      }
      catch_up = options_.catch_up_interval_s > 0 && Clock::now() >= next_catch_up;
      while (!catch_up && !jobs_.empty() && int(batch.size()) < options_.max_batch) {
        batch.push_back(std::move(jobs_.front()));
        jobs_.pop_front();
      }
    }
    if (catch_up) {
      bool agreed = false;
      try {
        agreed = CatchUp();
      } catch (const std::exception& e) {
        if (log_) log_(std::string("catch-up failed (serving the previous snapshot): ") + e.what());
      }
      next_catch_up = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(
                                             agreed ? options_.catch_up_interval_s : 0.2));
      continue;
    }
    if (!batch.empty()) SearchBatch(std::move(batch));
  }
  BroadcastCommand(comm_, kStop);
}

void MpiEngine::Run(SearchPlan plan, std::shared_ptr<const StopToken> stop,
                    std::function<void(SearchOutcome)> done) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!stopped_) {
      jobs_.push_back({std::move(plan), std::move(stop), std::move(done)});
    } else {
      SearchOutcome out;
      out.error = SearchError(SearchErrorCode::kUnavailable, "the service is stopping");
      out.plan = std::move(plan);
      done(std::move(out));
      return;
    }
  }
  wake_.notify_all();
}

void MpiEngine::SearchBatch(std::vector<Job> jobs) {
  // Calls cancelled or expired while queued finish here without a round.
  std::vector<Job> live;
  for (Job& job : jobs) {
    if (job.stop->cancelled() || job.stop->expired()) {
      SearchOutcome out;
      out.error = job.stop->cancelled()
                      ? SearchError(SearchErrorCode::kCancelled, "cancelled")
                      : SearchError(SearchErrorCode::kDeadlineExceeded, "deadline exceeded");
      out.plan = std::move(job.plan);
      job.done(std::move(out));
    } else {
      live.push_back(std::move(job));
    }
  }
  if (live.empty()) return;
  proto::ShardBatch batch;
  for (size_t i = 0; i < live.size(); ++i) EncodeShardQuery(live[i].plan, i, *live[i].stop, batch.add_queries());
  BroadcastCommand(comm_, kSearch);
  proto::ShardBatch sent;
  sent.ParseFromString(BroadcastBytes(comm_, batch.SerializeAsString()));
  std::vector<SearchOutcome> local;
  const std::vector<proto::ShardReply> replies = node_->SearchRound(sent, &local);
  for (size_t i = 0; i < live.size(); ++i) {
    SearchOutcome out = std::move(local[i]);
    MergeShardResults(replies, int(i), &out);
    live[i].done(std::move(out));
  }
}

std::shared_ptr<const CatalogueInfo> MpiEngine::Info() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return info_;
}

std::optional<proto::SampleMeta> MpiEngine::GetSample(const std::string& id) const {
  return node_->catalogue().store().GetSample(id);
}

void MpiEngine::ForEachSample(const std::function<void(const proto::SampleMeta&)>& fn) const {
  node_->catalogue().store().ForEachSample(fn);
}

void RunShardWorker(ServingOptions serving, MPI_Comm comm, MpiOptions options,
                    std::function<void(const std::string&)> log) {
  ShardNode node(std::move(serving), comm, options.threads, std::move(log));
  for (;;) {
    switch (BroadcastCommand(comm, 0)) {
      case kCatchUp:
        node.CatchUpRound(nullptr);
        break;
      case kSearch: {
        proto::ShardBatch batch;
        batch.ParseFromString(BroadcastBytes(comm, ""));
        node.SearchRound(batch, nullptr);
        break;
      }
      case kStop:
        return;
      default:
        throw std::runtime_error("unknown command from rank 0");
    }
  }
}

}  // namespace textile::query
