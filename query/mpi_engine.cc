#include "query/mpi_engine.h"

#include <chrono>
#include <climits>
#include <stdexcept>
#include <thread>

#include "indexer/index/feature_proto.h"
#include "proto/query_shard.pb.h"
#include "query/worker_pool.h"

namespace textile::query {
namespace {

using Clock = std::chrono::steady_clock;

enum Command : int64_t { kCatchUp = 1, kSearch = 2, kStop = 3 };

// Completes a request without keeping a core busy: Open MPI's blocking calls poll, and a rank
// waiting for rank 0's next command would otherwise spin for as long as the service is idle.
void WaitPolling(MPI_Request* request) {
  for (int spins = 0;; ++spins) {
    int done = 0;
    MPI_Test(request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    if (spins > 100) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

void Check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI ") + what + " failed");
}

int Count(size_t bytes) {
  if (bytes > size_t(INT_MAX)) throw std::runtime_error("MPI message over 2 GiB");
  return int(bytes);
}

// The command every rank waits for; rank 0 sends it.
int64_t BroadcastCommand(MPI_Comm comm, int64_t command) {
  MPI_Request request;
  Check(MPI_Ibcast(&command, 1, MPI_INT64_T, 0, comm, &request), "Ibcast");
  WaitPolling(&request);
  return command;
}

std::string BroadcastBytes(MPI_Comm comm, std::string bytes) {
  int64_t size = int64_t(bytes.size());
  Check(MPI_Bcast(&size, 1, MPI_INT64_T, 0, comm), "Bcast");
  bytes.resize(size_t(size));
  Check(MPI_Bcast(bytes.data(), Count(bytes.size()), MPI_BYTE, 0, comm), "Bcast");
  return bytes;
}

// Every rank's `mine`, in rank order, on every rank (all) or on rank 0 (root_only).
std::vector<std::string> Gather(MPI_Comm comm, const std::string& mine, bool root_only) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int count = Count(mine.size());
  std::vector<int> counts(size), offsets(size);
  if (root_only)
    Check(MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm), "Gather");
  else
    Check(MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm), "Allgather");
  size_t total = 0;
  for (int r = 0; r < size; ++r) {
    offsets[r] = Count(total);
    total += size_t(counts[r]);
  }
  std::string all(root_only && rank != 0 ? 0 : total, '\0');
  if (root_only)
    Check(MPI_Gatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), offsets.data(),
                      MPI_BYTE, 0, comm),
          "Gatherv");
  else
    Check(MPI_Allgatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), offsets.data(),
                         MPI_BYTE, comm),
          "Allgatherv");
  std::vector<std::string> out;
  if (root_only && rank != 0) return out;
  for (int r = 0; r < size; ++r) out.push_back(all.substr(size_t(offsets[r]), size_t(counts[r])));
  return out;
}

void ToShard(const SearchPlan& plan, uint64_t id, const StopToken& stop, proto::ShardQuery* q) {
  q->set_id(id);
  for (const SearchTerm& t : plan.spec.terms) {
    auto* term = q->add_terms();
    term->set_method(t.key.method);
    term->set_data(t.key.data);
    if (t.key.transform != Transform::kNone) term->set_transform(ToString(t.key.transform));
    term->set_weight(t.weight);
  }
  for (const TableKey& key : plan.catalogue) q->add_catalogue(key.ToString());
  q->set_fused(plan.fused);
  q->set_default_fusion(plan.default_fusion);
  q->set_k(plan.spec.k);
  q->set_class_name(plan.spec.class_name);
  q->set_id_prefix(plan.spec.id_prefix);
  q->set_exclude_id(plan.spec.exclude_id);
  q->set_mode(int(plan.spec.mode));
  q->set_approx_candidates(plan.spec.approx_candidates);
  q->set_sample_id(plan.sample_id);
  q->set_query_id(plan.query_id);
  for (const auto& [key, values] : plan.vectors) {
    auto* v = q->add_vectors();
    v->set_table(key.ToString());
    v->mutable_values()->Assign(values.begin(), values.end());
  }
  const auto remaining = stop.deadline() - Clock::now();
  if (stop.deadline() != Clock::time_point::max())
    q->set_remaining_ms(std::max<int64_t>(
        1, std::chrono::duration_cast<std::chrono::milliseconds>(remaining).count()));
}

SearchPlan FromShard(const proto::ShardQuery& q) {
  SearchPlan plan;
  for (const auto& t : q.terms())
    plan.spec.terms.push_back({MakeTableKey(t.method(), t.data(), t.transform()), t.weight(), 1.0});
  for (const std::string& table : q.catalogue()) plan.catalogue.push_back(ParseTableKey(table));
  plan.fused = q.fused();
  plan.default_fusion = q.default_fusion();
  plan.spec.k = q.k();
  plan.spec.class_name = q.class_name();
  plan.spec.id_prefix = q.id_prefix();
  plan.spec.exclude_id = q.exclude_id();
  plan.spec.mode = SearchMode(q.mode());
  plan.spec.approx_candidates = q.approx_candidates();
  plan.sample_id = q.sample_id();
  plan.query_id = q.query_id();
  for (const auto& v : q.vectors())
    plan.vectors[ParseTableKey(v.table())].assign(v.values().begin(), v.values().end());
  return plan;
}

void AddVectors(const Snapshot& snapshot, const SampleLocation& where,
                google::protobuf::RepeatedPtrField<proto::ShardVector>* out) {
  const Segment& segment = *snapshot.segments[where.segment];
  for (const auto& [key, table] : segment.tables()) {
    const int32_t row = segment.row(key, where.slot);
    if (row < 0) continue;
    auto* v = out->Add();
    v->set_table(key.ToString());
    v->mutable_values()->Assign(table.row_values(row).begin(), table.row_values(row).end());
  }
}

}  // namespace

// What every rank does for each command: its catalogue, its pool, the collective steps.
class ShardNode {
 public:
  ShardNode(ServingOptions serving, MPI_Comm comm, int threads,
            std::function<void(const std::string&)> log)
      : comm_(comm), pool_(threads, 1 << 16), log_(std::move(log)) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    serving.catalogue.shard = rank_;
    serving.catalogue.shards = size_;
    catalogue_ = std::make_unique<ServingCatalogue>(std::move(serving));
  }

  int rank() const { return rank_; }
  int size() const { return size_; }
  ServingCatalogue& catalogue() { return *catalogue_; }

  // Collective. False when the ranks saw different store sequence numbers (a commit landed
  // between their catch-ups): nothing changes, try again. Rank 0 gets every rank's stats.
  bool CatchUpRound(std::vector<proto::ShardStats>* stats) {
    uint64_t seq = catalogue_->CatchUp();
    std::vector<uint64_t> seqs(size_);
    Check(MPI_Allgather(&seq, 1, MPI_UINT64_T, seqs.data(), 1, MPI_UINT64_T, comm_), "Allgather");
    for (uint64_t s : seqs)
      if (s != seq) return false;
    const auto current = catalogue_->Current();
    // Every rank published the same sequence last time, so all take this branch alike.
    if (!current || current->sequence != seq) {
      auto next = catalogue_->Prepare();
      next->scales = GlobalScales(*next);
      catalogue_->Publish(next);
      if (log_ && rank_ == 0 && current)
        log_("caught up: sequence " + std::to_string(seq));
    }
    const CatalogueInfo info = catalogue_->LocalInfo();
    proto::ShardStats mine;
    for (const auto& [key, table] : info.tables) {
      auto* t = mine.add_tables();
      t->set_method(key.method);
      t->set_data(key.data);
      if (key.transform != Transform::kNone) t->set_transform(ToString(key.transform));
      t->set_vectors(table.rows);
      t->set_dimensions(table.dims);
      t->set_directional(table.directional);
      t->set_bytes(table.bytes);
    }
    mine.set_samples(info.samples);
    mine.set_resident_bytes(info.resident_bytes);
    mine.set_memory_bytes(info.memory_bytes);
    mine.set_segments(info.segments);
    mine.set_load_s(info.load_s);
    const auto all = Gather(comm_, mine.SerializeAsString(), /*root_only=*/true);
    if (stats) {
      stats->clear();
      for (const std::string& bytes : all) stats->emplace_back().ParseFromString(bytes);
    }
    return true;
  }

  // Collective. Rank 0 gets every rank's reply (and its own finished plans).
  std::vector<proto::ShardReply> SearchRound(const proto::ShardBatch& batch,
                                             std::vector<SearchOutcome>* local) {
    const auto snapshot = catalogue_->Current();
    const int n = batch.queries_size();
    std::vector<SearchPlan> plans(n);
    std::vector<StopToken> stops(n);
    std::vector<grpc::Status> status(n);
    bool stored = false;
    for (int i = 0; i < n; ++i) {
      plans[i] = FromShard(batch.queries(i));
      if (batch.queries(i).remaining_ms() > 0)
        stops[i].SetDeadline(Clock::now() + std::chrono::milliseconds(batch.queries(i).remaining_ms()));
      stored |= !plans[i].sample_id.empty();
    }
    if (stored) {  // the stored query samples' vectors, from the ranks that hold them
      proto::ShardResolutions mine;
      for (int i = 0; i < n; ++i) {
        if (plans[i].sample_id.empty()) continue;
        if (const auto where = snapshot->Find(plans[i].sample_id)) {
          auto* item = mine.add_items();
          item->set_id(uint64_t(i));
          AddVectors(*snapshot, *where, item->mutable_vectors());
        }
      }
      for (const std::string& bytes : Gather(comm_, mine.SerializeAsString(), false)) {
        proto::ShardResolutions theirs;
        theirs.ParseFromString(bytes);
        for (const auto& item : theirs.items()) {
          SearchPlan& plan = plans[item.id()];
          if (!plan.vectors.empty()) continue;
          for (const auto& v : item.vectors())
            plan.vectors[ParseTableKey(v.table())].assign(v.values().begin(), v.values().end());
        }
      }
      for (int i = 0; i < n; ++i)
        if (!plans[i].sample_id.empty() && plans[i].vectors.empty())
          status[i] = grpc::Status(grpc::StatusCode::NOT_FOUND,
                                   "sample '" + plans[i].sample_id + "' is not in the catalogue");
    }
    std::vector<SearchOutcome> outcomes(n);
    pool_.ParallelFor(n, [&](int i) {
      if (!status[i].ok()) {
        outcomes[i].status = status[i];
        outcomes[i].plan = plans[i];
        return;
      }
      outcomes[i] = SearchResolved(*snapshot, std::move(plans[i]), &stops[i]);
    });
    proto::ShardReply reply;
    for (int i = 0; i < n; ++i) {
      auto* r = reply.add_results();
      r->set_id(uint64_t(i));
      r->set_code(int(outcomes[i].status.error_code()));
      r->set_message(outcomes[i].status.error_message());
      for (const Hit& hit : outcomes[i].hits)
        FillMatch(hit, outcomes[i].plan.spec, /*fused=*/true, r->add_matches());
      auto* s = r->mutable_stats();
      s->set_candidates(outcomes[i].counters.candidates);
      s->set_refined(outcomes[i].counters.refined);
      s->set_clusters_visited(outcomes[i].counters.clusters_visited);
      s->set_clusters_total(outcomes[i].counters.clusters_total);
      s->set_search_ms(outcomes[i].search_ms);
      r->set_snapshot(outcomes[i].snapshot);
    }
    std::vector<proto::ShardReply> replies;
    for (const std::string& bytes : Gather(comm_, reply.SerializeAsString(), true))
      replies.emplace_back().ParseFromString(bytes);
    if (local) *local = std::move(outcomes);
    return replies;
  }

 private:
  // The fusion scales over every rank's rows (query/fusion.h): the same on every rank and the
  // same as a single process's.
  std::map<TableKey, double> GlobalScales(const Snapshot& snapshot) {
    const LocalScaleRows local = CollectScaleRows(snapshot);
    const auto layouts = snapshot.Layouts();
    proto::ScaleIds mine;
    for (const std::string& id : local.shard.ids) mine.add_ids(id);
    for (const auto& [key, has] : local.shard.has) {
      auto* t = mine.add_tables();
      t->set_table(key.ToString());
      *t->mutable_layout() = index::ToProto(layouts.at(key)->Example(), "");
      std::string bytes(has.size(), '\0');
      for (size_t i = 0; i < has.size(); ++i) bytes[i] = has[i] ? 1 : 0;
      t->set_has(std::move(bytes));
    }
    std::vector<ScaleShard> shards;
    std::map<TableKey, std::shared_ptr<const TableLayout>> all_layouts = layouts;
    for (const std::string& bytes : Gather(comm_, mine.SerializeAsString(), false)) {
      proto::ScaleIds theirs;
      theirs.ParseFromString(bytes);
      ScaleShard& shard = shards.emplace_back();
      shard.ids.assign(theirs.ids().begin(), theirs.ids().end());
      for (const auto& t : theirs.tables()) {
        const TableKey key = ParseTableKey(t.table());
        if (!all_layouts.count(key))
          all_layouts[key] =
              std::make_shared<const TableLayout>(index::FromProto(t.layout()), key.transform);
        std::vector<bool>& has = shard.has[key];
        has.resize(t.has().size());
        for (size_t i = 0; i < has.size(); ++i) has[i] = t.has()[i] != 0;
      }
    }
    const ScaleDraw draw = DrawScalePairs(shards);
    std::vector<std::map<TableKey, std::vector<uint32_t>>> needed;
    for (int r = 0; r < size_; ++r) needed.push_back(NeededScaleRows(draw, r));
    proto::ScaleRows rows;
    for (const auto& [key, values] : ScaleRowValues(snapshot, local, needed[rank_])) {
      auto* t = rows.add_tables();
      t->set_table(key.ToString());
      t->mutable_values()->Assign(values.begin(), values.end());
    }
    std::vector<std::map<TableKey, std::vector<float>>> values;
    for (const std::string& bytes : Gather(comm_, rows.SerializeAsString(), false)) {
      proto::ScaleRows theirs;
      theirs.ParseFromString(bytes);
      auto& v = values.emplace_back();
      for (const auto& t : theirs.tables())
        v[ParseTableKey(t.table())].assign(t.values().begin(), t.values().end());
    }
    return ScalesFromDraw(draw, all_layouts, needed, values);
  }

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::unique_ptr<ServingCatalogue> catalogue_;
  WorkerPool pool_;
  std::function<void(const std::string&)> log_;
};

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
  info->ranks = node_->size();
  info->last_catch_up_unix_ms = node_->catalogue().last_catch_up_unix_ms();
  for (const proto::ShardStats& s : stats) {
    for (const auto& t : s.tables()) {
      TableInfo& table = info->tables[MakeTableKey(t.method(), t.data(), t.transform())];
      table.rows += t.vectors();
      table.dims = t.dimensions();
      table.directional = t.directional();
      table.bytes += t.bytes();
    }
    info->samples += s.samples();
    info->resident_bytes += s.resident_bytes();
    info->memory_bytes += s.memory_bytes();
    info->segments = std::max(info->segments, s.segments());
    info->load_s = std::max(info->load_s, s.load_s());
  }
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
      out.status = grpc::Status(grpc::StatusCode::UNAVAILABLE, "the service is stopping");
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
      out.status = job.stop->cancelled()
                       ? grpc::Status(grpc::StatusCode::CANCELLED, "cancelled")
                       : grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "deadline exceeded");
      out.plan = std::move(job.plan);
      job.done(std::move(out));
    } else {
      live.push_back(std::move(job));
    }
  }
  if (live.empty()) return;
  proto::ShardBatch batch;
  for (size_t i = 0; i < live.size(); ++i) ToShard(live[i].plan, i, *live[i].stop, batch.add_queries());
  BroadcastCommand(comm_, kSearch);
  proto::ShardBatch sent;
  sent.ParseFromString(BroadcastBytes(comm_, batch.SerializeAsString()));
  std::vector<SearchOutcome> local;
  const std::vector<proto::ShardReply> replies = node_->SearchRound(sent, &local);
  for (size_t i = 0; i < live.size(); ++i) {
    SearchOutcome out = std::move(local[i]);
    out.hits.clear();
    out.counters = {};
    double search_ms = 0;
    for (const proto::ShardReply& reply : replies) {
      const proto::ShardResult& r = reply.results(int(i));
      if (out.status.ok() && r.code() != 0)
        out.status = grpc::Status(grpc::StatusCode(r.code()), r.message());
      for (const auto& m : r.matches()) out.hits.push_back(HitFromMatch(m));
      out.counters.candidates += r.stats().candidates();
      out.counters.refined += r.stats().refined();
      out.counters.clusters_visited += r.stats().clusters_visited();
      out.counters.clusters_total += r.stats().clusters_total();
      search_ms = std::max(search_ms, r.stats().search_ms());
    }
    std::sort(out.hits.begin(), out.hits.end(), [](const Hit& a, const Hit& b) { return HitBefore(a, b); });
    if (out.hits.size() > size_t(out.plan.spec.k)) out.hits.resize(size_t(out.plan.spec.k));
    out.search_ms = search_ms;
    if (!out.status.ok()) out.hits.clear();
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
