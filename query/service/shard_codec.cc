#include "query/service/shard_codec.h"

#include <algorithm>
#include <chrono>

namespace textile::query {

void EncodeShardQuery(const SearchPlan& plan, uint64_t id, const StopToken& stop, proto::ShardQuery* q) {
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
  const auto remaining = stop.deadline() - std::chrono::steady_clock::now();
  if (stop.deadline() != std::chrono::steady_clock::time_point::max())
    q->set_remaining_ms(std::max<int64_t>(
        1, std::chrono::duration_cast<std::chrono::milliseconds>(remaining).count()));
}

SearchPlan DecodeShardQuery(const proto::ShardQuery& q) {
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

void AddStoredVectors(const Snapshot& snapshot, const SampleLocation& where,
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

proto::ShardStats EncodeShardStats(const CatalogueInfo& info) {
  proto::ShardStats stats;
  for (const auto& [key, table] : info.tables) {
    auto* t = stats.add_tables();
    t->set_method(key.method);
    t->set_data(key.data);
    if (key.transform != Transform::kNone) t->set_transform(ToString(key.transform));
    t->set_vectors(table.rows);
    t->set_dimensions(table.dims);
    t->set_directional(table.directional);
    t->set_bytes(table.bytes);
  }
  stats.set_samples(info.samples);
  stats.set_resident_bytes(info.resident_bytes);
  stats.set_memory_bytes(info.memory_bytes);
  stats.set_segments(info.segments);
  stats.set_load_s(info.load_s);
  return stats;
}

void AddShardStats(const proto::ShardStats& s, CatalogueInfo* info) {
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

void EncodeShardResult(const SearchOutcome& outcome, uint64_t id, proto::ShardResult* r) {
  r->set_id(id);
  // 0 for success, else the SearchErrorCode (the canonical status code's number).
  r->set_code(outcome.error ? int(outcome.error->code()) : 0);
  r->set_message(outcome.error ? outcome.error->what() : "");
  for (const Hit& hit : outcome.hits) FillMatch(hit, outcome.plan.spec, /*fused=*/true, r->add_matches());
  auto* s = r->mutable_stats();
  s->set_candidates(outcome.counters.candidates);
  s->set_refined(outcome.counters.refined);
  s->set_clusters_visited(outcome.counters.clusters_visited);
  s->set_clusters_total(outcome.counters.clusters_total);
  s->set_search_ms(outcome.search_ms);
  r->set_snapshot(outcome.snapshot);
}

void MergeShardResults(const std::vector<proto::ShardReply>& replies, int query,
                       SearchOutcome* out) {
  out->hits.clear();
  out->counters = {};
  double search_ms = 0;
  for (const proto::ShardReply& reply : replies) {
    const proto::ShardResult& r = reply.results(query);
    if (!out->error && r.code() != 0)
      out->error = SearchError(SearchErrorCode(r.code()), r.message());
    for (const auto& m : r.matches()) out->hits.push_back(HitFromMatch(m));
    out->counters.candidates += r.stats().candidates();
    out->counters.refined += r.stats().refined();
    out->counters.clusters_visited += r.stats().clusters_visited();
    out->counters.clusters_total += r.stats().clusters_total();
    search_ms = std::max(search_ms, r.stats().search_ms());
  }
  std::sort(out->hits.begin(), out->hits.end(),
            [](const Hit& a, const Hit& b) { return HitBefore(a, b); });
  if (out->hits.size() > size_t(out->plan.spec.k)) out->hits.resize(size_t(out->plan.spec.k));
  out->search_ms = search_ms;
  if (out->error) out->hits.clear();
}

}  // namespace textile::query
