// textile-fusion-study: P@1 and mAP of every (method, data) table, of its distance-side
// transforms and of fused rankings on real sets and labelled catalogues (docs/evaluation.md,
// "Fused rankings").
//
// Features come from the indexer's own code (features::FeatureExtractor on surfaces read by
// photometric::SurfaceFromPath: plain images are albedo-only samples, photometric directories
// are reconstructed); rankings from a brute-force scan with features::OffsetInvariantDistance on
// vectors passed through query::Apply (the table's Transform); fused distances from
// query::FusedDistance with the scales of query::DistanceScale over the gallery; scores from
// query/retrieval_metrics.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <numeric>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fftw3.h>
#include <nlohmann/json.hpp>

#include "indexer/features/feature_extractor.h"
#include "indexer/tools/reconstruct_flags.h"
#include "query/ranking/distance_transform.h"
#include "query/eval/distance_matrices.h"
#include "query/eval/labelled_set.h"
#include "query/ranking/fusion_defaults.h"
#include "query/eval/retrieval_metrics.h"

namespace fs = std::filesystem;
using namespace textile;
using features::DataType;
using features::FeatureVector;
using features::Method;
using nlohmann::json;
using query::FusionEntry;
using query::Transform;

namespace {

using eval::Combination;
using eval::DistanceMatrices;
using eval::Entries;
using eval::GreedySelect;
using eval::MeanAp;
using eval::Rank;
using eval::Resolve;
using Set = eval::LabelledSet;
using Matrices = DistanceMatrices;

// P@1 and mAP of each class's queries: where a ranking fails.
json PerClass(const Set& set, const Matrices& m, const std::vector<query::JudgedRanking>& r) {
  json out = json::array();
  for (int label = 0; label < int(set.classes.size()); ++label) {
    std::vector<query::JudgedRanking> mine;
    for (size_t q = 0; q < m.queries.size(); ++q)
      if (set.items[m.queries[q]].label == label) mine.push_back(r[q]);
    if (mine.empty()) continue;
    const query::RetrievalScores s = query::Score(mine);
    out.push_back({{"class", set.classes[label]}, {"p_at_1", s.p_at_1}, {"map", s.map}});
  }
  return out;
}

struct Study {
  Set set;
  Matrices m;
  double best_single_map = 0;
  json result;
};

json EntriesJson(std::span<const FusionEntry> entries) {
  json out = json::array();
  for (const FusionEntry& e : entries)
    out.push_back({{"method", features::ToString(e.method)},
                   {"data", features::ToString(e.data)},
                   {"transform", query::ToString(e.transform)},
                   {"weight", e.weight}});
  return out;
}

// Scores a fusion on a study, prints one line and adds it to the study's JSON.
void AddFused(Study& s, const std::string& name, std::span<const FusionEntry> entries,
              bool mean_scale = false) {
  const std::optional<Combination> c = Resolve(s.m, entries);
  if (!c) return;
  const std::vector<query::JudgedRanking> rankings =
      Rank(s.set, s.m, *c, mean_scale ? s.m.mean_scale : s.m.median_scale);
  const query::RetrievalScores r = query::Score(rankings);
  const std::string spec = query::ToString(entries);
  std::printf("%-18s %-28s P@1 %.3f  mAP %.3f  (%+.3f)  %s\n", s.set.name.c_str(),
              (name + (mean_scale ? " [mean]" : "")).c_str(), r.p_at_1, r.map,
              r.map - s.best_single_map, spec.c_str());
  s.result["fused"].push_back({{"name", name},
                               {"scale", mean_scale ? "mean" : "median"},
                               {"fusion", spec},
                               {"entries", EntriesJson(entries)},
                               {"p_at_1", r.p_at_1},
                               {"map", r.map},
                               {"map_gain_over_best_single", r.map - s.best_single_map},
                               {"per_class", PerClass(s.set, s.m, rankings)}});
  if (name.starts_with("default")) {  // recall-precision and ROC points of the defaults
    json curve = json::array();
    for (const query::CurvePoint& p : query::CutoffCurve(rankings))
      curve.push_back({{"k", p.cutoff},
                       {"precision", p.precision},
                       {"recall", p.recall},
                       {"fallout", p.fallout}});
    s.result["fused"].back()["curve"] = curve;
  }
}

// What a run scores, from the command line.
struct StudyOptions {
  std::string brodatz, kth, out_json, greedy_start, only_text;
  std::vector<std::string> catalogues, fuse_texts, greedy_exclude;
  int tile = 128, threads = 0, max_units = 4;
  double min_gain = 0.002;
  bool no_window = false, no_transforms = false, allow_outside_root = false;
  photometric::ReconstructOptions reconstruct;  // for photometric directories in --catalogue
};

void AddFlags(CLI::App& app, StudyOptions* o) {
  app.add_option("--brodatz", o->brodatz, "rotated Brodatz directory (D*/NAME.ANGLE.tiff)");
  app.add_option("--kth", o->kth, "KTH-TIPS directory (CLASS/*.png), all against all");
  app.add_option("--catalogue", o->catalogues, "manifest.jsonl with classes, all against all");
  app.add_flag("--allow-outside-root", o->allow_outside_root,
               "accept manifest paths outside the manifest's directory");
  app.add_option("--tile", o->tile, "Brodatz tile side in pixels")->capture_default_str();
  app.add_option("--threads", o->threads, "worker threads (0: all cores)");
  app.add_option("--fuse", o->fuse_texts, "also score TABLE[:WEIGHT],... (e.g. gabor/albedo,ring/albedo~centred:2)");
  app.add_option("--greedy-units", o->max_units, "weight selection: most units of weight")
      ->capture_default_str();
  app.add_option("--greedy-min-gain", o->min_gain, "weight selection: least mAP gain per unit")
      ->capture_default_str();
  app.add_option("--greedy-start", o->greedy_start, "weight selection: start from this fusion");
  app.add_option("--greedy-exclude", o->greedy_exclude, "weight selection: leave these methods out");
  app.add_option("--tables", o->only_text,
                 "compute only these tables (comma-separated names, or 'defaults': the tables of "
                 "the two defaults and of --fuse)");
  app.add_flag("--no-transforms", o->no_transforms, "stored tables only (no centred / sqrt tables)");
  app.add_flag("--no-window", o->no_window, "no circular window before the FFT (thesis)");
  app.add_option("--json", o->out_json, "write every figure as JSON to this file");
  tools::AddReconstructFlags(app, &o->reconstruct);
}

// The fusions of --fuse, the weight selection's start and the methods it leaves out.
struct Fusions {
  std::vector<std::vector<FusionEntry>> fuse;
  std::vector<FusionEntry> start;
  std::vector<Method> excluded;
};

Fusions ParseFusions(const StudyOptions& o) {
  Fusions f;
  for (const std::string& text : o.fuse_texts) f.fuse.push_back(query::ParseFusion(text));
  if (!o.greedy_start.empty()) f.start = query::ParseFusion(o.greedy_start);
  for (const std::string& name : o.greedy_exclude) f.excluded.push_back(features::ParseMethod(name));
  return f;
}

// The tables of --tables (empty: every table); throws on a bad name.
std::set<std::string> OnlyTables(const StudyOptions& o, const Fusions& fusions) {
  std::set<std::string> only;
  if (o.only_text == "defaults") {
    for (auto defaults : {query::DefaultAlbedoFusion(), query::DefaultPhotometricFusion()})
      for (const FusionEntry& e : defaults) only.insert(query::TableName(e));
    for (const auto& f : fusions.fuse)
      for (const FusionEntry& e : f) only.insert(query::TableName(e));
  } else if (!o.only_text.empty()) {
    for (const FusionEntry& e : query::ParseFusion(o.only_text)) only.insert(query::TableName(e));
  }
  return only;
}

// The extractor, computing only the methods of `only` when it names any.
eval::Featuriser MakeExtractor(const StudyOptions& o, const std::set<std::string>& only) {
  features::ExtractorOptions options;
  if (o.no_window) options.window = features::Window::kNone;
  eval::Featuriser extractor{features::FeatureExtractor(options)};
  if (!only.empty()) {
    extractor.methods.clear();
    for (Method method : features::kAllMethods)
      for (const std::string& name : only)
        if (name.starts_with(features::ToString(method) + "/") &&
            std::find(extractor.methods.begin(), extractor.methods.end(), method) ==
                extractor.methods.end())
          extractor.methods.push_back(method);
  }
  return extractor;
}

// Every set read and featurised, with its distance matrices; the samples left out counted in
// `sample_errors`.
std::vector<Study> LoadStudies(const StudyOptions& o, const eval::Featuriser& extractor,
                               const std::set<std::string>& only, int* sample_errors) {
  eval::LoadOptions load;
  load.threads = o.threads;
  load.tile = o.tile;
  load.reconstruct = o.reconstruct;
  load.allow_outside_root = o.allow_outside_root;
  load.progress_name = "textile-fusion-study";
  std::vector<Set> sets;
  if (!o.brodatz.empty()) sets.push_back(eval::LoadBrodatz(o.brodatz, extractor, load));
  if (!o.kth.empty()) sets.push_back(eval::LoadClassFolders("kth-tips", o.kth, extractor, load));
  for (const std::string& c : o.catalogues)
    sets.push_back(eval::LoadCatalogue(c, extractor, load));
  std::vector<Study> studies;
  for (Set& set : sets) {
    for (const std::string& error : set.errors)
      std::cerr << "textile-fusion-study: error: " << error << "\n";
    *sample_errors += int(set.errors.size());
    Study s;
    s.m = eval::ComputeMatrices(set, !o.no_transforms, only, o.threads, "textile-fusion-study");
    s.set = std::move(set);
    studies.push_back(std::move(s));
  }
  return studies;
}

// Every table of a study scored alone, and the best stored one.
void ScoreTables(Study& s) {
  const Matrices& m = s.m;
  s.result = {{"set", s.set.name},
              {"queries", m.queries.size()},
              {"gallery", m.gallery.size()},
              {"classes", s.set.classes.size()},
              {"tables", json::array()},
              {"fused", json::array()}};
  std::string best_name;
  for (int t = 0; t < int(m.tables.size()); ++t) {
    const std::vector<query::JudgedRanking> rankings = Rank(s.set, m, {{t, 1.0}}, m.median_scale);
    const query::RetrievalScores r = query::Score(rankings);
    const std::string name = query::TableName(m.tables[t]);
    std::printf("%-18s %-28s P@1 %.3f  mAP %.3f\n", s.set.name.c_str(), name.c_str(), r.p_at_1,
                r.map);
    s.result["tables"].push_back({{"table", name},
                                  {"method", features::ToString(m.tables[t].method)},
                                  {"data", features::ToString(m.tables[t].data)},
                                  {"transform", query::ToString(m.tables[t].transform)},
                                  {"p_at_1", r.p_at_1},
                                  {"map", r.map},
                                  {"scale_median", m.median_scale[t]},
                                  {"scale_mean", m.mean_scale[t]},
                                  {"per_class", PerClass(s.set, m, rankings)}});
    // "Every single method": the stored tables, as a user of one method gets them.
    if (m.tables[t].transform == Transform::kNone && r.map > s.best_single_map) {
      s.best_single_map = r.map;
      best_name = name;
    }
  }
  s.result["best_single"] = {{"table", best_name}, {"map", s.best_single_map}};
  std::printf("%-18s best single method: %s, mAP %.3f (fused lines give their gain over it)\n",
              s.set.name.c_str(), best_name.c_str(), s.best_single_map);
}

// The weight-selection rule on this set's pool (every table unless its method is excluded);
// nothing when --greedy-units is 0.
std::optional<std::vector<FusionEntry>> ChooseOn(Study& s, const StudyOptions& o,
                                                 const Fusions& fusions) {
  const Matrices& m = s.m;
  std::vector<int> pool;
  for (int t = 0; t < int(m.tables.size()); ++t)
    if (std::find(fusions.excluded.begin(), fusions.excluded.end(), m.tables[t].method) ==
        fusions.excluded.end())
      pool.push_back(t);
  if (o.max_units <= 0) return std::nullopt;
  const std::optional<Combination> from = Resolve(m, fusions.start);
  if (!from) {
    std::cerr << "textile-fusion-study: " << s.set.name << ": --greedy-start names a table "
              << "it lacks; selection starts from nothing\n";
  }
  return Entries(m, GreedySelect(s.set, m, from.value_or(Combination{}), pool, o.max_units,
                                 o.min_gain));
}

// Each study's tables, the defaults, --fuse and its own greedy choice; then each set's choice
// checked on every other set.
void ScoreStudies(std::vector<Study>& studies, const StudyOptions& o, const Fusions& fusions) {
  std::vector<std::pair<std::string, std::vector<FusionEntry>>> chosen;  // (set, greedy choice)
  for (Study& s : studies) {
    ScoreTables(s);
    for (bool mean : {false, true}) {
      AddFused(s, "default_albedo", query::DefaultAlbedoFusion(), mean);
      AddFused(s, "default_photometric", query::DefaultPhotometricFusion(), mean);
    }
    for (size_t k = 0; k < fusions.fuse.size(); ++k)
      AddFused(s, "fuse" + std::to_string(k + 1), fusions.fuse[k]);
    const std::optional<std::vector<FusionEntry>> g = ChooseOn(s, o, fusions);
    if (!g) continue;
    AddFused(s, "chosen_on:" + s.set.name, *g);
    chosen.push_back({s.set.name, *g});
  }
  for (Study& s : studies)
    for (const auto& [from, entries] : chosen)
      if (from != s.set.name) AddFused(s, "chosen_on:" + from, entries);
}

// --json: every figure; false when the file cannot be written.
bool WriteJson(const std::string& path, const std::vector<Study>& studies) {
  json out = {{"default_albedo", query::ToString(query::DefaultAlbedoFusion())},
              {"default_photometric", query::ToString(query::DefaultPhotometricFusion())},
              {"sets", json::array()}};
  for (const Study& s : studies) out["sets"].push_back(s.result);
  std::ofstream f(path);
  f << out.dump(1) << "\n";
  return bool(f);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"P@1 and mAP of every table, its transforms and fused rankings (textile-fusion-study)"};
  StudyOptions o;
  AddFlags(app, &o);
  CLI11_PARSE(app, argc, argv);
  if (o.brodatz.empty() && o.kth.empty() && o.catalogues.empty()) {
    std::cerr << app.help();
    return 2;
  }
  Fusions fusions;
  try {
    fusions = ParseFusions(o);
  } catch (const std::exception& e) {
    std::cerr << "textile-fusion-study: " << e.what() << "\n";
    return 2;
  }
  std::set<std::string> only;
  try {
    only = OnlyTables(o, fusions);
  } catch (const std::exception& e) {
    std::cerr << "textile-fusion-study: --tables: " << e.what() << "\n";
    return 2;
  }
  // Deterministic FFT plans (as textile-index): the planner stops after its ESTIMATE pass, so
  // figures repeat bit for bit and the many image sizes of KTH-TIPS do not each cost a
  // second of FFTW_MEASURE planning.
  fftw_set_timelimit(0);
  o.threads = o.threads > 0 ? o.threads : std::max(1, int(std::thread::hardware_concurrency()));
  const eval::Featuriser extractor = MakeExtractor(o, only);

  std::vector<Study> studies;
  int sample_errors = 0;
  try {
    studies = LoadStudies(o, extractor, only, &sample_errors);
  } catch (const std::exception& e) {
    std::cerr << "textile-fusion-study: " << e.what() << "\n";
    return 2;
  }
  ScoreStudies(studies, o, fusions);
  if (!o.out_json.empty() && !WriteJson(o.out_json, studies)) {
    std::cerr << "textile-fusion-study: cannot write " << o.out_json << "\n";
    return 2;
  }
  if (sample_errors > 0) {
    std::cerr << "textile-fusion-study: " << sample_errors << " samples left out (errors above)\n";
    return 1;
  }
  return 0;
}
