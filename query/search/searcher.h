#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "query/tables/snapshot.h"
#include "query/tables/table_layout.h"

namespace textile::query {

enum class SearchMode {
  kExact,        // lower bounds prune, exact distances refine: equals kBruteForce
  kApproximate,  // exact distances only for the nearest candidates by the lower bound
  kBruteForce,   // every visible row of every segment (the reference)
};

// One table of a ranking: distance contributes weight * d / scale (a single-table search is one
// term with weight 1 and scale 1, so its distance is d exactly).
struct SearchTerm {
  TableKey key;
  double weight = 1;
  double scale = 1;
};

struct SearchSpec {
  std::vector<SearchTerm> terms;
  int k = 10;
  std::string class_name;  // filter: only this class
  std::string id_prefix;   // filter: only ids with this prefix
  std::string exclude_id;  // leave this id out (exclude self)
  SearchMode mode = SearchMode::kExact;
  int approx_candidates = 0;  // kApproximate: refined candidates (0: 4 k)
  // Where Hit::rotation_deg comes from when no term is directional: this table's best offset
  // between the query and each match (not ranked; the query must have its vector).
  std::optional<TableKey> rotation;
};

// The query's values per table (the layout of the store's vectors of that table).
using QueryVectors = std::map<TableKey, std::vector<float>>;

struct TermDistance {
  double distance = 0;
  double rotation_deg = 0;
};

struct Hit {
  std::string id;
  std::string class_name;
  double distance = 0;
  double rotation_deg = 0;  // of the highest-weighted directional term, or SearchSpec::rotation
  std::vector<TermDistance> terms;  // one per SearchSpec term
};

// The one result order: distance, then id (so ties are deterministic and shards merge alike).
inline bool HitBefore(double da, std::string_view ia, double db, std::string_view ib) {
  return da < db || (da == db && ia < ib);
}
inline bool HitBefore(const Hit& a, const Hit& b) {
  return HitBefore(a.distance, a.id, b.distance, b.id);
}

struct SearchCounters {
  int64_t candidates = 0;  // visible rows the search looked at
  int64_t refined = 0;     // exact distances computed
  int64_t scanned = 0;     // rows whose projection bound was computed
  int64_t boxes = 0;       // block boxes checked (ClusterIndex: a block skipped with one check)
  int64_t clusters_visited = 0;
  int64_t clusters_total = 0;
};

// Cancellation and deadline of one search, checked between clusters.
class StopToken {
 public:
  void Cancel() { cancelled_.store(true); }
  void SetDeadline(std::chrono::steady_clock::time_point deadline) { deadline_ = deadline; }
  bool cancelled() const { return cancelled_.load(); }
  bool expired() const { return std::chrono::steady_clock::now() >= deadline_; }
  std::chrono::steady_clock::time_point deadline() const { return deadline_; }

 private:
  std::atomic<bool> cancelled_{false};
  std::chrono::steady_clock::time_point deadline_ = std::chrono::steady_clock::time_point::max();
};

class SearchStopped : public std::runtime_error {
 public:
  explicit SearchStopped(bool deadline)
      : std::runtime_error(deadline ? "deadline exceeded" : "cancelled"), deadline_(deadline) {}
  bool deadline() const { return deadline_; }

 private:
  bool deadline_;
};

// The k best visible samples of a snapshot that have every term's table, in HitBefore order.
// kExact returns exactly what kBruteForce returns (same distances, bit for bit: both call
// TableLayout::Distance and add the terms in the same order). Pruning uses only bounds that
// the lower-bound space guarantees, lowered by a margin for float rounding (1e-5 of the
// query's plus the table's largest norm for the lower bounds, 1e-4 for the float projections:
// far above the ~1e-7 relative error of the stored embeddings and the FFT, and far below the
// distances that decide a ranking). Throws std::invalid_argument for a query vector that is missing or
// has the wrong size, SearchStopped when `stop` says so.
std::vector<Hit> Search(const Snapshot& snapshot, const SearchSpec& spec,
                        const QueryVectors& query, const StopToken* stop = nullptr,
                        SearchCounters* counters = nullptr);

}  // namespace textile::query
