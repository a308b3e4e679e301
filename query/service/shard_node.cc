#include "query/service/shard_node.h"

#include <chrono>

#include "indexer/core/parallel_for.h"
#include "indexer/features/feature_proto.h"
#include "query/service/mpi_collectives.h"
#include "query/service/shard_codec.h"

namespace textile::query {

ShardNode::ShardNode(ServingOptions serving, MPI_Comm comm, int threads,
                     std::function<void(const std::string&)> log)
    : comm_(comm), threads_(threads), log_(std::move(log)) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  serving.catalogue.shard = rank_;
  serving.catalogue.shards = size_;
  catalogue_ = std::make_unique<ServingCatalogue>(std::move(serving));
}

bool ShardNode::CatchUpRound(std::vector<proto::ShardStats>* stats) {
  uint64_t seq = catalogue_->CatchUp();
  std::vector<uint64_t> seqs(size_);
  CheckMpi(MPI_Allgather(&seq, 1, MPI_UINT64_T, seqs.data(), 1, MPI_UINT64_T, comm_), "Allgather");
  for (uint64_t s : seqs)
    if (s != seq) return false;
  const auto current = catalogue_->Current();
  // Every rank published the same sequence last time, so all take this branch alike.
  if (!current || current->sequence != seq) {
    auto next = catalogue_->Prepare();
    next->scales = GlobalScales(*next);
    catalogue_->Publish(next);
    if (log_ && rank_ == 0 && current) log_("caught up: sequence " + std::to_string(seq));
  }
  const proto::ShardStats mine = EncodeShardStats(catalogue_->LocalInfo());
  const auto all = GatherBytes(comm_, mine.SerializeAsString(), /*root_only=*/true);
  if (stats) {
    stats->clear();
    for (const std::string& bytes : all) stats->emplace_back().ParseFromString(bytes);
  }
  return true;
}

std::vector<proto::ShardReply> ShardNode::SearchRound(const proto::ShardBatch& batch,
                                                      std::vector<SearchOutcome>* local) {
  const auto snapshot = catalogue_->Current();
  const int n = batch.queries_size();
  std::vector<SearchPlan> plans(n);
  std::vector<StopToken> stops(n);
  std::vector<std::optional<SearchError>> errors(n);
  for (int i = 0; i < n; ++i) {
    plans[i] = DecodeShardQuery(batch.queries(i));
    if (batch.queries(i).remaining_ms() > 0)
      stops[i].SetDeadline(std::chrono::steady_clock::now() +
                           std::chrono::milliseconds(batch.queries(i).remaining_ms()));
  }
  ResolveStoredQueries(*snapshot, &plans, &errors);
  std::vector<SearchOutcome> outcomes(n);
  textile::ParallelFor(size_t(n), threads_, [&](size_t i) {
    if (errors[i]) {
      outcomes[i].error = errors[i];
      outcomes[i].plan = plans[i];
      return;
    }
    outcomes[i] = SearchResolved(*snapshot, std::move(plans[i]), &stops[i]);
  });
  proto::ShardReply reply;
  for (int i = 0; i < n; ++i) EncodeShardResult(outcomes[i], uint64_t(i), reply.add_results());
  std::vector<proto::ShardReply> replies;
  for (const std::string& bytes : GatherBytes(comm_, reply.SerializeAsString(), true))
    replies.emplace_back().ParseFromString(bytes);
  if (local) *local = std::move(outcomes);
  return replies;
}

void ShardNode::ResolveStoredQueries(const Snapshot& snapshot, std::vector<SearchPlan>* plans,
                                     std::vector<std::optional<SearchError>>* errors) {
  bool stored = false;
  for (const SearchPlan& plan : *plans) stored |= !plan.sample_id.empty();
  if (!stored) return;  // every rank sees the same batch, so all skip the collective alike
  proto::ShardResolutions mine;
  for (size_t i = 0; i < plans->size(); ++i) {
    if ((*plans)[i].sample_id.empty()) continue;
    if (const auto where = snapshot.Find((*plans)[i].sample_id)) {
      auto* item = mine.add_items();
      item->set_id(uint64_t(i));
      AddStoredVectors(snapshot, *where, item->mutable_vectors());
    }
  }
  for (const std::string& bytes : GatherBytes(comm_, mine.SerializeAsString(), false)) {
    proto::ShardResolutions theirs;
    theirs.ParseFromString(bytes);
    for (const auto& item : theirs.items()) {
      SearchPlan& plan = (*plans)[item.id()];
      if (!plan.vectors.empty()) continue;
      for (const auto& v : item.vectors())
        plan.vectors[ParseTableKey(v.table())].assign(v.values().begin(), v.values().end());
    }
  }
  for (size_t i = 0; i < plans->size(); ++i)
    if (!(*plans)[i].sample_id.empty() && (*plans)[i].vectors.empty())
      (*errors)[i] = SampleNotFound((*plans)[i].sample_id);
}

std::map<TableKey, double> ShardNode::GlobalScales(const Snapshot& snapshot) {
  const LocalScaleRows local = CollectScaleRows(snapshot);
  const auto layouts = snapshot.Layouts();
  proto::ScaleIds mine;
  for (const std::string& id : local.shard.ids) mine.add_ids(id);
  for (const auto& [key, has] : local.shard.has) {
    auto* t = mine.add_tables();
    t->set_table(key.ToString());
    *t->mutable_layout() = features::ToProto(layouts.at(key)->Example(), "");
    std::string bytes(has.size(), '\0');
    for (size_t i = 0; i < has.size(); ++i) bytes[i] = has[i] ? 1 : 0;
    t->set_has(std::move(bytes));
  }
  std::vector<ScaleShard> shards;
  std::map<TableKey, std::shared_ptr<const TableLayout>> all_layouts = layouts;
  for (const std::string& bytes : GatherBytes(comm_, mine.SerializeAsString(), false)) {
    proto::ScaleIds theirs;
    theirs.ParseFromString(bytes);
    ScaleShard& shard = shards.emplace_back();
    shard.ids.assign(theirs.ids().begin(), theirs.ids().end());
    for (const auto& t : theirs.tables()) {
      const TableKey key = ParseTableKey(t.table());
      if (!all_layouts.count(key))
        all_layouts[key] =
            std::make_shared<const TableLayout>(features::FromProto(t.layout()), key.transform);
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
  for (const std::string& bytes : GatherBytes(comm_, rows.SerializeAsString(), false)) {
    proto::ScaleRows theirs;
    theirs.ParseFromString(bytes);
    auto& v = values.emplace_back();
    for (const auto& t : theirs.tables())
      v[ParseTableKey(t.table())].assign(t.values().begin(), t.values().end());
  }
  return ScalesFromDraw(draw, all_layouts, needed, values);
}

}  // namespace textile::query
