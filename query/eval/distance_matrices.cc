#include "query/eval/distance_matrices.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "indexer/features/distance.h"
#include "query/ranking/distance_transform.h"

namespace textile::eval {
using features::FeatureVector;
using query::FusionEntry;
using query::Transform;

std::optional<int> DistanceMatrices::Find(const FusionEntry& e) const {
  for (int t = 0; t < int(tables.size()); ++t)
    if (query::TableName(tables[t]) == query::TableName(e)) return t;
  return std::nullopt;
}

DistanceMatrices ComputeMatrices(const LabelledSet& set, bool with_transforms,
                                 const std::set<std::string>& only, int threads,
                                 const std::string& progress_name) {
  DistanceMatrices m;
  if (set.items.empty()) throw std::runtime_error(set.name + ": no samples");
  std::vector<int> source;  // stored table index of each table
  for (int i = 0; i < int(set.items[0].features.size()); ++i) {
    const FeatureVector& f = set.items[0].features[i];
    for (Transform tr : {Transform::kNone, Transform::kCentred, Transform::kSqrt}) {
      if (!query::Applicable(tr, f.method) || (tr != Transform::kNone && !with_transforms))
        continue;
      const FusionEntry table{f.method, f.data, tr, 1.0};
      if (!only.empty() && !only.count(query::TableName(table))) continue;
      m.tables.push_back(table);
      source.push_back(i);
    }
  }
  for (const Item& item : set.items) {
    if (item.features.size() != set.items[0].features.size())
      throw std::runtime_error("sample '" + item.id + "': other data types than '" +
                               set.items[0].id + "'");
  }
  for (int i = 0; i < int(set.items.size()); ++i) {
    if (!set.items[i].gallery) continue;
    m.gallery.push_back(i);
    m.gallery_labels.push_back(set.items[i].label);
  }
  for (int i = 0; i < int(set.items.size()); ++i) {
    if (!set.items[i].query) continue;
    m.queries.push_back(i);
    int pos = -1;
    if (set.exclude_self) {
      pos = int(std::lower_bound(m.gallery.begin(), m.gallery.end(), i) - m.gallery.begin());
      if (pos == int(m.gallery.size()) || m.gallery[pos] != i) pos = -1;
    }
    m.query_in_gallery.push_back(pos);
  }
  const size_t T = m.tables.size(), Q = m.queries.size(), G = m.gallery.size();
  m.d.assign(T, std::vector<double>(Q * G));
  for (size_t t = 0; t < T; ++t) {
    // The table as the query service holds it: every vector through the entry's transform.
    std::vector<FeatureVector> table;
    table.reserve(set.items.size());
    for (const Item& item : set.items)
      table.push_back(query::Apply(m.tables[t].transform, item.features[source[t]]));
    const std::string name = query::TableName(m.tables[t]);
    std::vector<double> cpu_ms(Q);
    ParallelFor(Q, threads,
                progress_name.empty() ? "" : progress_name + " " + set.name + " " + name + " queries",
                [&](size_t q) {
                  const double start = ThreadCpuMs();
                  const FeatureVector& a = table[m.queries[q]];
                  for (size_t g = 0; g < G; ++g)
                    m.d[t][q * G + g] =
                        features::OffsetInvariantDistance(a, table[m.gallery[g]]).distance;
                  cpu_ms[q] = ThreadCpuMs() - start;
                  return true;
                });
    m.scan_ms.push_back(Q ? std::accumulate(cpu_ms.begin(), cpu_ms.end(), 0.0) / Q : 0);
    std::vector<const FeatureVector*> stored;
    for (int g : m.gallery) stored.push_back(&table[g]);
    m.median_scale.push_back(query::DistanceScale(stored));
    const std::vector<double> sample = query::SampledPairDistances(stored);
    m.mean_scale.push_back(
        sample.empty() ? 1 : std::accumulate(sample.begin(), sample.end(), 0.0) / sample.size());
  }
  return m;
}

std::optional<Combination> Resolve(const DistanceMatrices& m,
                                   std::span<const FusionEntry> entries) {
  Combination c;
  for (const FusionEntry& e : entries) {
    const std::optional<int> t = m.Find(e);
    if (!t) return std::nullopt;
    c.push_back({*t, e.weight});
  }
  return c;
}

std::vector<FusionEntry> Entries(const DistanceMatrices& m, const Combination& c) {
  std::vector<FusionEntry> out;
  for (const auto& [t, w] : c) {
    FusionEntry e = m.tables[t];
    e.weight = w;
    out.push_back(e);
  }
  return out;
}

std::vector<query::JudgedRanking> Rank(const LabelledSet& set, const DistanceMatrices& m,
                                       const Combination& c, const std::vector<double>& scales) {
  const size_t Q = m.queries.size(), G = m.gallery.size();
  const std::vector<FusionEntry> entries = Entries(m, c);
  std::vector<double> term_scales;
  for (const auto& term : c) term_scales.push_back(scales[term.first]);
  std::vector<query::JudgedRanking> rankings(Q);
  std::vector<double> row(G), per_term(c.size());
  std::vector<int> ranked_labels;
  for (size_t q = 0; q < Q; ++q) {
    for (size_t g = 0; g < G; ++g) {
      for (size_t k = 0; k < c.size(); ++k) per_term[k] = m.d[c[k].first][q * G + g];
      row[g] = query::FusedDistance(entries, per_term, term_scales);
    }
    ranked_labels.clear();
    for (int g : query::RankByDistance(row, m.query_in_gallery[q]))
      ranked_labels.push_back(m.gallery_labels[g]);
    rankings[q] = query::Judge(set.items[m.queries[q]].label, ranked_labels);
  }
  return rankings;
}

double MeanAp(const LabelledSet& set, const DistanceMatrices& m, const Combination& c,
              const std::vector<double>& scales) {
  return query::Score(Rank(set, m, c, scales)).map;
}

Combination GreedySelect(const LabelledSet& set, const DistanceMatrices& m, Combination best,
                         const std::vector<int>& pool, int max_units, double min_gain,
                         std::vector<Combination>* steps) {
  double best_map = best.empty() ? 0 : MeanAp(set, m, best, m.median_scale);
  for (int unit = 0; unit < max_units; ++unit) {
    Combination step_best;
    double step_map = -1;
    for (int t : pool) {
      Combination c = best;
      auto it = std::find_if(c.begin(), c.end(), [&](const auto& term) { return term.first == t; });
      if (it == c.end())
        c.push_back({t, 1.0});
      else
        it->second += 1;
      const double map = MeanAp(set, m, c, m.median_scale);
      if (map > step_map) {
        step_map = map;
        step_best = c;
      }
    }
    if (!best.empty() && step_map < best_map + min_gain) break;
    best = step_best;
    best_map = step_map;
    if (steps) steps->push_back(best);
  }
  return best;
}

}  // namespace textile::eval
