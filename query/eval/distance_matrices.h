#pragma once

#include <optional>
#include <set>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "query/eval/labelled_set.h"
#include "query/ranking/fusion_defaults.h"
#include "query/eval/retrieval_metrics.h"

namespace textile::eval {

// Brute-force distances of every query of a set to every gallery item, for each table (a stored
// (method, data) table, or one passed through a distance-side transform, query::Apply), with the
// tables' fusion scales over the gallery (query::DistanceScale): what the fused rankings of
// textile-fusion-study and textile-eval's configuration search are scored on.
struct DistanceMatrices {
  std::vector<query::FusionEntry> tables;  // weight unused
  std::vector<int> queries, gallery;       // item indices
  std::vector<int> query_in_gallery;       // gallery position of each query, or -1
  std::vector<int> gallery_labels;
  std::vector<std::vector<double>> d;  // [table][q * G + g]
  std::vector<double> median_scale, mean_scale;
  // CPU ms per query of the brute-force scan of the gallery with features::OffsetInvariantDistance.
  std::vector<double> scan_ms;

  std::optional<int> Find(const query::FusionEntry& e) const;
};

// `only`: the table names to compute (empty: every table); progress lines are named by
// progress_name (none when empty). Throws std::runtime_error on an empty
// set or items with other tables than the first.
DistanceMatrices ComputeMatrices(const LabelledSet& set, bool with_transforms,
                                 const std::set<std::string>& only, int threads,
                                 const std::string& progress_name = "textile-eval");

// A fusion resolved on the matrices' tables: (table, weight) pairs; nullopt when one is missing
// (e.g. normal data on a set of plain images).
using Combination = std::vector<std::pair<int, double>>;
std::optional<Combination> Resolve(const DistanceMatrices& m,
                                   std::span<const query::FusionEntry> entries);
std::vector<query::FusionEntry> Entries(const DistanceMatrices& m, const Combination& c);

// Every query's ranking of the gallery under the fused distance (query::FusedDistance with the
// given per-table scales), judged against its class.
std::vector<query::JudgedRanking> Rank(const LabelledSet& set, const DistanceMatrices& m,
                                       const Combination& c, const std::vector<double>& scales);
double MeanAp(const LabelledSet& set, const DistanceMatrices& m, const Combination& c,
              const std::vector<double>& scales);

// The rule the fused defaults were chosen by (docs/evaluation.md, "Fused rankings"): from nothing (or `start`), add
// one unit of weight to the table that raises mAP most, until a step gains less than min_gain
// or max_units are spent; weights are small integers and few tables are non-zero. `pool`: the
// tables it may use. Scored with the median scales. `steps` (optional) receives the fusion
// after every unit added, in order.
Combination GreedySelect(const LabelledSet& set, const DistanceMatrices& m, Combination start,
                         const std::vector<int>& pool, int max_units, double min_gain,
                         std::vector<Combination>* steps = nullptr);

}  // namespace textile::eval
