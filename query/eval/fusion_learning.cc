#include "query/eval/fusion_learning.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>

#include "indexer/features/feature_proto.h"

namespace textile::eval {
namespace {

using query::FusionEntry;

// m restricted to the queries at positions `rows` of m.queries and the gallery at positions
// `cols` of m.gallery (both ascending); a query stays left out of its own ranking.
DistanceMatrices Restrict(const DistanceMatrices& m, const std::vector<int>& rows,
                          const std::vector<int>& cols) {
  DistanceMatrices r;
  r.tables = m.tables;
  r.median_scale = m.median_scale;
  r.mean_scale = m.mean_scale;
  for (int c : cols) {
    r.gallery.push_back(m.gallery[c]);
    r.gallery_labels.push_back(m.gallery_labels[c]);
  }
  for (int q : rows) {
    r.queries.push_back(m.queries[q]);
    const auto it = std::lower_bound(r.gallery.begin(), r.gallery.end(), m.queries[q]);
    r.query_in_gallery.push_back(it != r.gallery.end() && *it == m.queries[q]
                                     ? int(it - r.gallery.begin())
                                     : -1);
  }
  const size_t G = m.gallery.size(), RG = cols.size();
  r.d.assign(m.d.size(), std::vector<double>(rows.size() * RG));
  for (size_t t = 0; t < m.d.size(); ++t)
    for (size_t q = 0; q < rows.size(); ++q)
      for (size_t g = 0; g < RG; ++g) r.d[t][q * RG + g] = m.d[t][size_t(rows[q]) * G + cols[g]];
  return r;
}

// Fold of every item: each class's items (in id order) dealt round the folds in turn, the
// dealing carried on from class to class so the folds stay within one item of each other.
std::vector<int> StratifiedFolds(const LabelledSet& set, int folds) {
  std::vector<int> fold(set.items.size(), 0);
  int next = 0;
  for (int label = 0; label < int(set.classes.size()); ++label)
    for (size_t i = 0; i < set.items.size(); ++i)
      if (set.items[i].label == label) fold[i] = next++ % folds;
  return fold;
}

std::vector<int> PoolIndices(const DistanceMatrices& m, const std::vector<std::string>& pool) {
  std::vector<int> out;
  for (int t = 0; t < int(m.tables.size()); ++t)
    if (std::find(pool.begin(), pool.end(), query::TableName(m.tables[t])) != pool.end())
      out.push_back(t);
  if (out.empty()) throw std::invalid_argument("learn-fusion: none of the catalogue's tables may be used");
  return out;
}

}  // namespace

void FusionLearningOptions::Check() const {
  if (folds < 2) throw std::invalid_argument("folds must be at least 2 (" + std::to_string(folds) + ")");
  if (max_units < 1)
    throw std::invalid_argument("max_units must be at least 1 (" + std::to_string(max_units) + ")");
  if (!(min_gain >= 0 && min_gain < 1))
    throw std::invalid_argument("min_gain must be in [0, 1) (" + std::to_string(min_gain) + ")");
  if (max_samples < 4)
    throw std::invalid_argument("max_samples must be at least 4 (" + std::to_string(max_samples) + ")");
  if (threads < 1) throw std::invalid_argument("threads must be at least 1 (" + std::to_string(threads) + ")");
}

LabelledSet CatalogueSet(const store::FeatureStore& store, const std::vector<std::string>& tables,
                         int max_samples) {
  LabelledSet set;
  set.name = store.dir().filename().string();
  std::vector<proto::SampleMeta> labelled;
  store.ForEachSample([&](const proto::SampleMeta& meta) {
    if (!meta.class_name().empty()) labelled.push_back(meta);
  });
  const size_t stride = labelled.size() > size_t(max_samples)
                            ? (labelled.size() + max_samples - 1) / size_t(max_samples)
                            : 1;
  std::map<std::string, size_t> index_of;
  std::set<std::string> classes;
  for (size_t i = 0; i < labelled.size(); i += stride) {
    index_of[labelled[i].id()] = set.items.size();
    Item& item = set.items.emplace_back();
    item.id = labelled[i].id();
    item.features.resize(tables.size());
    classes.insert(labelled[i].class_name());
  }
  std::vector<std::vector<bool>> has(tables.size(), std::vector<bool>(set.items.size(), false));
  for (size_t t = 0; t < tables.size(); ++t) {
    const size_t slash = tables[t].find('/');
    store.ForEachFeature(tables[t].substr(0, slash), tables[t].substr(slash + 1),
                         [&](const proto::FeatureVector& p) {
                           const auto it = index_of.find(p.sample_id());
                           if (it == index_of.end()) return;
                           set.items[it->second].features[t] = features::FromProto(p);
                           has[t][it->second] = true;
                         });
  }
  set.classes.assign(classes.begin(), classes.end());
  std::vector<Item> kept;
  std::map<int, int> per_class;
  for (size_t i = 0; i < set.items.size(); ++i) {
    std::string missing;
    for (size_t t = 0; t < tables.size(); ++t)
      if (!has[t][i]) missing += (missing.empty() ? "" : ", ") + tables[t];
    if (!missing.empty()) {
      set.errors.push_back("sample '" + set.items[i].id + "': no " + missing);
      continue;
    }
    const std::string& name = labelled[i * stride].class_name();
    set.items[i].label = int(std::lower_bound(set.classes.begin(), set.classes.end(), name) -
                             set.classes.begin());
    ++per_class[set.items[i].label];
    kept.push_back(std::move(set.items[i]));
  }
  set.items = std::move(kept);
  const int usable = int(std::count_if(per_class.begin(), per_class.end(),
                                       [](const auto& c) { return c.second >= 2; }));
  if (usable < 2)
    throw std::runtime_error("store " + store.dir().string() + ": " + std::to_string(usable) +
                             " classes with two or more labelled samples; learn-fusion needs two "
                             "(the manifest's \"class\")");
  return set;
}

FusionLearningReport LearnFusion(const LabelledSet& set, const DistanceMatrices& m,
                                 const std::vector<std::string>& pool,
                                 std::span<const FusionEntry> generic,
                                 const FusionLearningOptions& options,
                                 const std::function<void(const std::string&)>& log) {
  options.Check();
  const std::vector<int> tables = PoolIndices(m, pool);
  const std::optional<Combination> generic_c = Resolve(m, generic);
  if (!generic_c)
    throw std::invalid_argument("learn-fusion: the generic default " + query::ToString(generic) +
                                " needs tables the catalogue lacks");
  const int n = int(m.queries.size());
  if (int(m.gallery.size()) != n) throw std::invalid_argument("learn-fusion: matrices must be all against all");
  const std::vector<int> fold = StratifiedFolds(set, options.folds);
  std::vector<int> everyone(n);
  for (int i = 0; i < n; ++i) everyone[i] = i;

  FusionLearningReport report;
  std::vector<query::JudgedRanking> learned, base;
  for (int f = 0; f < options.folds; ++f) {
    std::vector<int> train, test;
    for (int i = 0; i < n; ++i) (fold[m.queries[i]] == f ? test : train).push_back(i);
    if (test.empty()) continue;
    const Combination c = GreedySelect(set, Restrict(m, train, train), {}, tables,
                                       options.max_units, options.min_gain);
    const DistanceMatrices held_out = Restrict(m, test, everyone);
    const auto mine = Rank(set, held_out, c, m.median_scale);
    const auto theirs = Rank(set, held_out, *generic_c, m.median_scale);
    learned.insert(learned.end(), mine.begin(), mine.end());
    base.insert(base.end(), theirs.begin(), theirs.end());
    char line[160];
    std::snprintf(line, sizeof line, "fold %d: %zu held out, mAP %.3f (generic %.3f): ", f + 1,
                  test.size(), query::Score(mine).map, query::Score(theirs).map);
    report.lines.push_back(line + query::ToString(Entries(m, c)));
    if (log) log(report.lines.back());
  }
  const query::RetrievalScores cv = query::Score(learned), generic_cv = query::Score(base);
  query::CatalogueRanking& r = report.ranking;
  r.entries = Entries(m, GreedySelect(set, m, {}, tables, options.max_units, options.min_gain));
  r.cv_map = cv.map;
  r.cv_p_at_1 = cv.p_at_1;
  r.generic_cv_map = generic_cv.map;
  r.generic_cv_p_at_1 = generic_cv.p_at_1;
  r.samples = n;
  r.classes = int(set.classes.size());
  r.folds = options.folds;
  return report;
}

}  // namespace textile::eval
