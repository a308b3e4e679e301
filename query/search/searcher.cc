#include "query/search/searcher.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string_view>

#include "query/tables/vector_math.h"

namespace textile::query {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Rounding margins of the bounds, relative to the norms involved (see Search in searcher.h):
// lower bounds are double sums of float data (the stored embedding's rounding, ~1e-7);
// projections are float dot products and sums over up to ~1000 terms (~1e-5 at worst).
constexpr double kRelativeSlack = 1e-5;
constexpr double kProjectionSlack = 1e-4;

struct PreparedTerm {
  const TableLayout* layout = nullptr;
  double coefficient = 1;
  std::span<const float> values;
  std::vector<float> lb;  // the query's lower-bound vector
  double norm = 0;
  // The query's FFT spectra computed once (the same numbers as TableLayout::Distance).
  std::shared_ptr<const features::PreparedQuery> prepared;
};

struct Candidate {
  double d = 0;
  std::string_view id;
  uint32_t segment = 0;
  uint32_t slot = 0;
};

struct CandidateLess {
  bool operator()(const Candidate& a, const Candidate& b) const {
    return HitBefore(a.d, a.id, b.d, b.id);
  }
};

// The k best candidates so far: a max-heap in HitBefore order.
class TopK {
 public:
  explicit TopK(size_t k) : k_(k) { heap_.reserve(k + 1); }
  bool full() const { return heap_.size() >= k_; }
  // Bounds above this cannot enter (a bound equal to it can: a tie with a smaller id).
  double limit() const { return full() ? heap_.front().d : kInf; }
  void Offer(const Candidate& c) {
    if (!full()) {
      heap_.push_back(c);
      std::push_heap(heap_.begin(), heap_.end(), CandidateLess());
    } else if (CandidateLess()(c, heap_.front())) {
      std::pop_heap(heap_.begin(), heap_.end(), CandidateLess());
      heap_.back() = c;
      std::push_heap(heap_.begin(), heap_.end(), CandidateLess());
    }
  }
  std::vector<Candidate> Sorted() {
    std::sort(heap_.begin(), heap_.end(), CandidateLess());
    return std::move(heap_);
  }

 private:
  size_t k_;
  std::vector<Candidate> heap_;
};

// What one segment needs for a search: its index and, per query term, its table and rows.
struct SegmentPlan {
  size_t segment = 0;
  const Segment* seg = nullptr;
  const ClusterIndex* index = nullptr;
  std::vector<int> query_term;                // per index term
  std::vector<std::vector<float>> projected;  // per index term: P L(q)
  std::vector<const FeatureTable*> tables;    // per query term
  std::vector<const std::vector<int32_t>*> rows;
  std::optional<uint32_t> class_index;
  double slack = 0;             // margin of the lower bounds (double sums of float data)
  double projection_slack = 0;  // of the projection bounds (float sums)
};

void CheckStop(const StopToken* stop) {
  if (!stop) return;
  if (stop->cancelled()) throw SearchStopped(false);
  if (stop->expired()) throw SearchStopped(true);
}


// The index covering most of the ranking's weight among those whose tables the query has.
const ClusterIndex* ChooseIndex(const Segment& seg, const SearchSpec& spec,
                                const std::vector<PreparedTerm>& terms) {
  const ClusterIndex* best = nullptr;
  double best_cover = -1;
  for (const auto& index : seg.indexes()) {
    double cover = 0;
    bool subset = true;
    for (const IndexTerm& it : index->terms()) {
      auto q = std::find_if(spec.terms.begin(), spec.terms.end(),
                            [&](const SearchTerm& t) { return t.key == it.key; });
      if (q == spec.terms.end()) {
        subset = false;
        break;
      }
      cover += terms[q - spec.terms.begin()].coefficient;
    }
    if (subset && cover > best_cover) best = index.get(), best_cover = cover;
  }
  return best;
}

// One cluster of one segment plan with a lower bound on the distance of each of its members.
struct ClusterRef {
  double bound;
  uint32_t plan;
  uint32_t cluster;
};

// The clusters of a pruned search in visiting order: `seeds` (each segment's cluster whose
// centroid is nearest) first, then every cluster in increasing bound order.
struct ClusterOrder {
  std::vector<ClusterRef> refs;
  size_t seeds = 0;

  bool IsSeed(const ClusterRef& ref) const {
    for (size_t s = 0; s < seeds; ++s)
      if (refs[s].plan == ref.plan && refs[s].cluster == ref.cluster) return true;
    return false;
  }
};

// A row that passed the bounds, waiting to be refined; its per-term bounds start at `bounds`
// in PrunedScan::pending_bounds.
struct Pending {
  double bound;
  uint32_t slot;
  uint32_t bounds;
};

// A row of a cluster entered before `keep` candidates are known, by its projection bound.
struct Opening {
  double bound;
  uint32_t pos;
};

// The working state of one pruned search.
struct PrunedScan {
  PrunedScan(bool by_bound, size_t keep, size_t terms)
      : by_bound(by_bound), keep(keep), top(keep), rows(terms), bounds(terms) {}

  bool by_bound;  // rank by the full lower bound (true) or by the exact distance
  size_t keep;
  TopK top;
  std::vector<int32_t> rows;   // the admitted row's table rows, per term
  std::vector<double> bounds;  // its lower bound, per term
  // A cluster's rows that pass the bounds wait here and are refined in increasing bound order,
  // so the first exact distances are those of the likeliest neighbours: the k-th distance
  // falls fast and the rest of the cluster is pruned by it (best-first, as in Hjaltason and
  // Samet's incremental nearest-neighbour search), not refined in storage order.
  std::vector<Pending> pending;
  std::vector<double> pending_bounds;
  std::vector<Opening> opening;
  std::vector<uint32_t> taken;  // positions of the cluster already ranked, increasing
};

class Searcher {
 public:
  Searcher(const Snapshot& snapshot, const SearchSpec& spec, const QueryVectors& query,
           const StopToken* stop, SearchCounters* counters)
      : snapshot_(snapshot), spec_(spec), stop_(stop), counters_(counters) {
    if (spec.terms.empty()) throw std::invalid_argument("a search needs at least one table");
    if (spec.k <= 0) throw std::invalid_argument("k must be positive");
    const auto layouts = snapshot.Layouts();
    for (const SearchTerm& term : spec.terms) {
      auto layout = layouts.find(term.key);
      if (layout == layouts.end())
        throw std::invalid_argument("table " + term.key.ToString() + " is not loaded");
      auto values = query.find(term.key);
      if (values == query.end())
        throw std::invalid_argument("the query has no " + term.key.ToString() + " vector");
      const TableLayout& l = *layout->second;
      if (int(values->second.size()) != l.dims())
        throw std::invalid_argument("query " + term.key.ToString() + " vector has " +
                                    std::to_string(values->second.size()) + " values, the table " +
                                    std::to_string(l.dims()));
      PreparedTerm p;
      p.layout = &l;
      if (!(term.weight >= 0) || !(term.scale > 0) || !std::isfinite(term.weight))
        throw std::invalid_argument(term.key.ToString() + ": weight must be >= 0, scale > 0");
      p.coefficient = term.weight / term.scale;
      p.values = values->second;
      double norm = 0;
      for (float v : p.values) {
        if (!std::isfinite(v))
          throw std::invalid_argument("query " + term.key.ToString() + " vector is not finite");
        norm += double(v) * v;
      }
      p.norm = std::sqrt(norm);
      std::vector<float> embedding(l.embedding_dims());
      l.Embed(p.values, embedding);
      p.lb.resize(l.lb_dims());
      l.LowerBoundVector(p.values, embedding, p.lb);
      p.prepared = std::make_shared<const features::PreparedQuery>(p.values, l.parts(), l.method());
      terms_.push_back(std::move(p));
    }
    rotation_term_ = -1;
    for (size_t t = 0; t < terms_.size(); ++t)
      if (terms_[t].layout->directional() &&
          (rotation_term_ < 0 || spec.terms[t].weight > spec.terms[rotation_term_].weight))
        rotation_term_ = int(t);
    if (rotation_term_ < 0 && spec.rotation) {
      auto layout = layouts.find(*spec.rotation);
      auto values = query.find(*spec.rotation);
      if (layout != layouts.end() && values != query.end() &&
          int(values->second.size()) == layout->second->dims()) {
        rotation_layout_ = layout->second.get();
        rotation_query_ = std::make_shared<const features::PreparedQuery>(
            values->second, rotation_layout_->parts(), rotation_layout_->method());
      }
    }
    for (size_t s = 0; s < snapshot.segments.size(); ++s) {
      if (auto plan = Plan(s)) plans_.push_back(std::move(*plan));
    }
  }

  std::vector<Hit> Run() {
    std::vector<Candidate> found;
    switch (spec_.mode) {
      case SearchMode::kBruteForce:
        found = BruteForce();
        break;
      case SearchMode::kExact:
        found = Pruned(/*by_bound=*/false, size_t(spec_.k));
        break;
      case SearchMode::kApproximate: {
        const int r = spec_.approx_candidates > 0 ? spec_.approx_candidates : 4 * spec_.k;
        std::vector<Candidate> nearest = Pruned(/*by_bound=*/true, size_t(std::max(r, spec_.k)));
        TopK top(spec_.k);
        for (Candidate c : nearest) {
          const SegmentPlan& plan = PlanOf(c.segment);
          c.d = Exact(plan, c.slot, kInf, nullptr);
          top.Offer(c);
        }
        found = top.Sorted();
        break;
      }
    }
    std::vector<Hit> hits;
    for (const Candidate& c : found) hits.push_back(MakeHit(c));
    return hits;
  }

 private:
  std::optional<SegmentPlan> Plan(size_t s) {
    const Segment& seg = *snapshot_.segments[s];
    SegmentPlan plan;
    plan.segment = s;
    plan.seg = &seg;
    for (size_t t = 0; t < terms_.size(); ++t) {
      const FeatureTable* table = seg.table(spec_.terms[t].key);
      if (!table) return std::nullopt;  // no sample here has every table
      plan.tables.push_back(table);
      plan.rows.push_back(seg.rows(spec_.terms[t].key));
      plan.slack += terms_[t].coefficient *
                    (kRelativeSlack * (terms_[t].norm + table->max_norm()) + 1e-9);
      plan.projection_slack += terms_[t].coefficient *
                               (kProjectionSlack * (terms_[t].norm + table->max_norm()) + 1e-9);
    }
    if (!spec_.class_name.empty()) {
      plan.class_index = seg.FindClass(spec_.class_name);
      if (!plan.class_index) return std::nullopt;
    }
    plan.index = ChooseIndex(seg, spec_, terms_);
    if (!plan.index) return std::nullopt;
    for (const IndexTerm& it : plan.index->terms()) {
      const int t = int(std::find_if(spec_.terms.begin(), spec_.terms.end(),
                                     [&](const SearchTerm& q) { return q.key == it.key; }) -
                        spec_.terms.begin());
      const int i = int(plan.query_term.size());
      plan.query_term.push_back(t);
      plan.projected.emplace_back(plan.index->projection_dims(i));
      plan.index->Project(i, terms_[t].lb, plan.projected.back());
    }
    return plan;
  }

  const SegmentPlan& PlanOf(uint32_t segment) const {
    for (const SegmentPlan& p : plans_)
      if (p.segment == segment) return p;
    throw std::logic_error("no plan for segment");
  }

  // Filters and rows: false when the slot is not a candidate of this search.
  bool Admit(const SegmentPlan& plan, uint32_t slot, int32_t* rows) const {
    if (snapshot_.IsHidden(plan.segment, slot)) return false;
    if (plan.class_index && plan.seg->class_index(slot) != *plan.class_index) return false;
    const std::string& id = plan.seg->id(slot);
    if (!spec_.id_prefix.empty() && !std::string_view(id).starts_with(spec_.id_prefix)) return false;
    if (!spec_.exclude_id.empty() && id == spec_.exclude_id) return false;
    for (size_t t = 0; t < terms_.size(); ++t) {
      rows[t] = (*plan.rows[t])[slot];
      if (rows[t] < 0) return false;
    }
    return true;
  }

  // The fused (or single) distance; with `bounds` (each term's lower bound), stops and returns
  // infinity once the partial sum plus the remaining bounds passes `limit`.
  double Exact(const SegmentPlan& plan, uint32_t slot, double limit, const double* bounds) const {
    double d = 0;
    for (size_t t = 0; t < terms_.size(); ++t) {
      const int32_t row = (*plan.rows[t])[slot];
      d += terms_[t].coefficient * terms_[t].prepared->Distance(plan.tables[t]->row_values(row)).distance;
      if (bounds && t + 1 < terms_.size()) {
        double rest = 0;
        for (size_t u = t + 1; u < terms_.size(); ++u) rest += terms_[u].coefficient * bounds[u];
        if (d + rest - plan.slack > limit) return kInf;
      }
    }
    return d;
  }

  std::vector<Candidate> BruteForce() {
    TopK top(spec_.k);
    std::vector<int32_t> rows(terms_.size());
    for (const SegmentPlan& plan : plans_) {
      for (uint32_t slot = 0; slot < plan.seg->size(); ++slot) {
        if ((slot & 1023) == 0) CheckStop(stop_);
        if (!Admit(plan, slot, rows.data())) continue;
        if (counters_) ++counters_->candidates, ++counters_->refined;
        top.Offer({Exact(plan, slot, kInf, nullptr), plan.seg->id(slot), uint32_t(plan.segment), slot});
      }
    }
    return top.Sorted();
  }

  // Clusters in increasing bound order; rows by projection bound, full bound, then (by_bound
  // false) the exact distance or (true) the full bound itself as the ranking key.
  std::vector<Candidate> Pruned(bool by_bound, size_t keep) {
    const ClusterOrder order = OrderClusters();
    PrunedScan scan(by_bound, keep, terms_.size());
    for (size_t o = 0; o < order.refs.size(); ++o) {
      const ClusterRef& ref = order.refs[o];
      if (o < order.seeds) {
        if (ref.bound > scan.top.limit()) continue;
      } else {
        if (ref.bound > scan.top.limit()) break;  // and so are all after it
        if (order.IsSeed(ref)) continue;          // searched first
      }
      CheckStop(stop_);
      if (counters_) ++counters_->clusters_visited;
      SearchCluster(plans_[ref.plan], ref.cluster, &scan);
    }
    return scan.top.Sorted();
  }

  // Every cluster's bound. Each segment's cluster whose centroid is nearest is searched first:
  // it holds the likeliest neighbours, so the k-th distance is tight before the clusters are
  // taken in bound order (wide clusters have bounds near 0 and would otherwise come first in
  // any order).
  ClusterOrder OrderClusters() const {
    ClusterOrder order;
    std::vector<ClusterRef> seeds;
    for (uint32_t p = 0; p < plans_.size(); ++p) {
      const SegmentPlan& plan = plans_[p];
      const ClusterIndex& index = *plan.index;
      if (counters_) counters_->clusters_total += index.clusters();
      double nearest = kInf;
      for (int c = 0; c < index.clusters(); ++c) {
        double bound = 0, box = 0, centre = 0;
        for (size_t i = 0; i < plan.query_term.size(); ++i) {
          const PreparedTerm& term = terms_[plan.query_term[i]];
          const double distance = index.CentroidDistance(int(i), c, term.lb);
          bound += term.coefficient * index.ClusterBound(int(i), c, distance);
          box += term.coefficient * index.ClusterBoxBound(int(i), c, plan.projected[i]);
          centre += term.coefficient * distance;
        }
        // Both bound every member: the ball in the full space, the box in P's.
        order.refs.push_back(
            {std::max(bound - plan.slack, box - plan.projection_slack), p, uint32_t(c)});
        if (centre < nearest) {
          nearest = centre;
          if (seeds.empty() || seeds.back().plan != p) seeds.push_back(order.refs.back());
          else seeds.back() = order.refs.back();
        }
      }
    }
    std::sort(order.refs.begin(), order.refs.end(),
              [](const ClusterRef& a, const ClusterRef& b) { return a.bound < b.bound; });
    order.refs.insert(order.refs.begin(), seeds.begin(), seeds.end());
    order.seeds = seeds.size();
    return order;
  }

  // One cluster: its opening rows when `keep` candidates are not known yet, then its blocks,
  // then the rows those left pending.
  void SearchCluster(const SegmentPlan& plan, uint32_t cluster, PrunedScan* scan) {
    scan->taken.clear();
    if (!scan->top.full()) OpenCluster(plan, cluster, scan);
    ScanBlocks(plan, cluster, scan);
    if (!scan->pending.empty()) RefinePending(plan, scan);
  }

  // A cluster entered before `keep` candidates are known (the first one) would take every
  // row's full bound against no limit; its `keep` rows nearest in the projection are ranked
  // first instead, so that the rest of it is pruned against their k-th distance.
  void OpenCluster(const SegmentPlan& plan, uint32_t cluster, PrunedScan* scan) {
    const ClusterIndex& index = *plan.index;
    std::vector<Opening>& opening = scan->opening;
    opening.clear();
    for (uint32_t pos = index.begin(int(cluster)); pos < index.end(int(cluster)); ++pos)
      if (Admit(plan, index.slot(pos), scan->rows.data()))
        opening.push_back({ProjectionBound(plan, pos), pos});
    const size_t take = std::min(scan->keep, opening.size());
    std::nth_element(opening.begin(), opening.begin() + take, opening.end(),
                     [](const Opening& a, const Opening& b) { return a.bound < b.bound; });
    for (size_t i = 0; i < take; ++i) {
      const uint32_t slot = index.slot(opening[i].pos);
      Admit(plan, slot, scan->rows.data());
      double d;
      if (scan->by_bound) {
        d = FullBound(plan, kInf, scan);
        if (counters_) ++counters_->candidates;
      } else {
        d = Exact(plan, slot, kInf, nullptr);
        if (counters_) ++counters_->refined;
      }
      scan->top.Offer({d, plan.seg->id(slot), uint32_t(plan.segment), slot});
      scan->taken.push_back(opening[i].pos);
    }
    std::sort(scan->taken.begin(), scan->taken.end());
  }

  // The cluster's blocks past their box bound, and in them the rows past the projection and
  // full bounds: offered (by_bound) or left pending for the exact distance.
  void ScanBlocks(const SegmentPlan& plan, uint32_t cluster, PrunedScan* scan) {
    const ClusterIndex& index = *plan.index;
    TopK& top = scan->top;
    size_t next_taken = 0;
    for (uint32_t block = index.first_block(int(cluster));
         block < index.first_block(int(cluster) + 1); ++block) {
      if (top.limit() < kInf && BlockBound(plan, block) - plan.projection_slack > top.limit())
        continue;
      for (uint32_t pos = index.block_begin(block); pos < index.block_begin(block + 1); ++pos) {
        while (next_taken < scan->taken.size() && scan->taken[next_taken] < pos) ++next_taken;
        if (next_taken < scan->taken.size() && scan->taken[next_taken] == pos) continue;  // ranked above
        const uint32_t slot = index.slot(pos);
        const double limit = top.limit();
        if (limit < kInf && ProjectionBound(plan, pos) - plan.projection_slack > limit) continue;
        if (!Admit(plan, slot, scan->rows.data())) continue;
        if (counters_) ++counters_->candidates;
        const double total = FullBound(plan, limit, scan);
        if (total - plan.slack > limit) continue;
        if (scan->by_bound) {
          top.Offer({total, plan.seg->id(slot), uint32_t(plan.segment), slot});
          continue;
        }
        scan->pending.push_back({total, slot, uint32_t(scan->pending_bounds.size())});
        scan->pending_bounds.insert(scan->pending_bounds.end(), scan->bounds.begin(),
                                    scan->bounds.end());
      }
    }
  }

  // The pending rows in increasing bound order, refined until the bound passes the k-th distance.
  void RefinePending(const SegmentPlan& plan, PrunedScan* scan) {
    std::sort(scan->pending.begin(), scan->pending.end(),
              [](const Pending& a, const Pending& b) { return a.bound < b.bound; });
    for (const Pending& p : scan->pending) {
      const double limit = scan->top.limit();
      if (p.bound - plan.slack > limit) break;  // and so are all after it
      const double d = Exact(plan, p.slot, limit, scan->pending_bounds.data() + p.bounds);
      if (counters_) ++counters_->refined;
      if (d < kInf) scan->top.Offer({d, plan.seg->id(p.slot), uint32_t(plan.segment), p.slot});
    }
    scan->pending.clear();
    scan->pending_bounds.clear();
  }

  // A block's box bound in the projection (counted in counters_->boxes).
  double BlockBound(const SegmentPlan& plan, uint32_t block) const {
    double bound = 0;
    for (size_t i = 0; i < plan.query_term.size(); ++i)
      bound += terms_[plan.query_term[i]].coefficient *
               plan.index->BlockBound(int(i), block, plan.projected[i]);
    if (counters_) ++counters_->boxes;
    return bound;
  }

  // The projection bound of the cluster row at `pos` (counted in counters_->scanned).
  double ProjectionBound(const SegmentPlan& plan, uint32_t pos) const {
    double bound = 0;
    for (size_t i = 0; i < plan.query_term.size(); ++i)
      bound += terms_[plan.query_term[i]].coefficient *
               std::sqrt(double(SquaredL2(plan.projected[i].data(),
                                          plan.index->projection(int(i), pos),
                                          plan.index->projection_dims(int(i)))));
    if (counters_) ++counters_->scanned;
    return bound;
  }

  // The full lower bound of the admitted row (scan->rows), each term's in scan->bounds; it stops
  // once the sum is past `limit` (+ slack), and then what it returns is too.
  double FullBound(const SegmentPlan& plan, double limit, PrunedScan* scan) const {
    double total = 0;
    for (size_t t = 0; t < terms_.size(); ++t) {
      const PreparedTerm& term = terms_[t];
      double limit_sq = kInf;
      if (limit < kInf && term.coefficient > 0) {
        const double room = (limit + plan.slack - total) / term.coefficient;
        limit_sq = room > 0 ? room * room : 0;
      }
      const FeatureTable& table = *plan.tables[t];
      const int32_t row = scan->rows[t];
      scan->bounds[t] = std::sqrt(term.layout->LowerBoundSq(term.lb, table.values(row),
                                                            table.embedding(row), limit_sq));
      total += term.coefficient * scan->bounds[t];
      if (total - plan.slack > limit) break;
    }
    return total;
  }

  Hit MakeHit(const Candidate& c) const {
    const SegmentPlan& plan = PlanOf(c.segment);
    Hit hit;
    hit.id = plan.seg->id(c.slot);
    hit.class_name = plan.seg->class_name(c.slot);
    hit.distance = c.d;
    for (size_t t = 0; t < terms_.size(); ++t) {
      const int32_t row = (*plan.rows[t])[c.slot];
      const auto r = terms_[t].prepared->Distance(plan.tables[t]->row_values(row));
      hit.terms.push_back({r.distance, r.rotation_deg});
    }
    if (rotation_term_ >= 0) {
      hit.rotation_deg = hit.terms[rotation_term_].rotation_deg;
    } else if (rotation_query_) {
      const FeatureTable* table = plan.seg->table(*spec_.rotation);
      const int32_t row = table ? plan.seg->row(*spec_.rotation, c.slot) : -1;
      if (row >= 0) hit.rotation_deg = rotation_query_->Distance(table->row_values(row)).rotation_deg;
    }
    return hit;
  }

  const Snapshot& snapshot_;
  const SearchSpec& spec_;
  const StopToken* stop_;
  SearchCounters* counters_;
  std::vector<PreparedTerm> terms_;
  int rotation_term_ = -1;
  const TableLayout* rotation_layout_ = nullptr;
  std::shared_ptr<const features::PreparedQuery> rotation_query_;
  std::vector<SegmentPlan> plans_;
};

}  // namespace

std::vector<Hit> Search(const Snapshot& snapshot, const SearchSpec& spec, const QueryVectors& query,
                        const StopToken* stop, SearchCounters* counters) {
  return Searcher(snapshot, spec, query, stop, counters).Run();
}

}  // namespace textile::query
