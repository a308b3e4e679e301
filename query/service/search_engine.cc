#include "query/service/search_engine.h"

#include <chrono>

namespace textile::query {

SearchOutcome RunOnSnapshot(const Snapshot& snapshot, SearchPlan plan, const StopToken* stop) {
  try {
    ResolveStoredQuery(snapshot, &plan);
  } catch (const SearchError& e) {
    SearchOutcome out;
    out.error = e;
    out.snapshot = snapshot.sequence;
    out.plan = std::move(plan);
    return out;
  }
  return SearchResolved(snapshot, std::move(plan), stop);
}

SearchOutcome SearchResolved(const Snapshot& snapshot, SearchPlan plan, const StopToken* stop) {
  SearchOutcome out;
  out.snapshot = snapshot.sequence;
  try {
    FinishPlan(snapshot, &plan);
  } catch (const SearchError& e) {
    out.error = e;
  }
  if (!out.error) {
    ApplyScales(snapshot.scales, plan.fused, &plan.spec);
    const auto layouts = snapshot.Layouts();
    bool present = true;
    for (const SearchTerm& t : plan.spec.terms) present = present && layouts.count(t.key);
    const auto start = std::chrono::steady_clock::now();
    try {
      if (present) out.hits = Search(snapshot, plan.spec, plan.vectors, stop, &out.counters);
    } catch (const SearchStopped& e) {
      out.error = SearchError(
          e.deadline() ? SearchErrorCode::kDeadlineExceeded : SearchErrorCode::kCancelled,
          e.what());
    } catch (const std::invalid_argument& e) {
      out.error = SearchError(SearchErrorCode::kInvalidArgument, e.what());
    }
    out.search_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }
  out.plan = std::move(plan);
  return out;
}

}  // namespace textile::query
