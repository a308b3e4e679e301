// textile-fusion-study: P@1 and mAP of every (method, data) table, of its distance-side
// transforms and of fused rankings on real sets and labelled catalogues (issue 8, "Fusion" and
// "Accuracy"; README "Fusion").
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

#include "indexer/core/sample_error.h"
#include "indexer/core/progress_reporter.h"
#include "indexer/features/distance.h"
#include "indexer/features/feature_extractor.h"
#include "indexer/io/catalogue.h"
#include "indexer/photometric/surface_from_path.h"
#include "indexer/tools/reconstruct_flags.h"
#include "query/distance_transform.h"
#include "query/fusion_defaults.h"
#include "query/retrieval_metrics.h"

namespace fs = std::filesystem;
using namespace textile;
using features::DataType;
using features::FeatureVector;
using features::Method;
using nlohmann::json;
using query::FusionEntry;
using query::Transform;

namespace {

struct Item {
  std::string id;
  int label = 0;
  bool gallery = true;
  bool query = true;
  std::vector<FeatureVector> features;  // the stored tables, extractor order
};

// One evaluation protocol: queries are ranked against the gallery; with exclude_self the two
// are the same items and a query is left out of its own ranking.
struct Set {
  std::string name;
  std::vector<std::string> classes;
  std::vector<Item> items;
  bool exclude_self = true;
};

// Samples that could not be read or featurised (reported on stderr; the exit status is then 1).
int sample_errors = 0;

// A job yields the items of one file (Brodatz: its 16 tiles).
using Job = std::function<std::vector<Item>()>;

// Runs fn(i) for i in [0, n) on `threads` threads (fn returns false for a failed item), with
// the progress line of every tool (done/total, rate, ETA, failures) at most once a second.
void ParallelFor(size_t n, int threads, const std::string& what,
                 const std::function<bool(size_t)>& fn) {
  std::atomic<size_t> next{0};
  std::mutex progress_mutex;
  ProgressReporter progress("textile-fusion-study " + what, int64_t(n));
  const auto worker = [&] {
    for (size_t i; (i = next++) < n;) {
      const bool ok = fn(i);
      std::lock_guard lock(progress_mutex);
      progress.Add(!ok);
      progress.MaybePrint();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (n > 1) progress.PrintNow();
}

// The indexer's extractor with the methods a study needs (all unless --tables names fewer).
struct Featuriser {
  features::FeatureExtractor extractor;
  std::vector<Method> methods{features::kAllMethods.begin(), features::kAllMethods.end()};

  std::vector<FeatureVector> operator()(const Surface& surface) const {
    const std::vector<DataType> data = features::FeatureExtractor::AvailableDataTypes(surface);
    return extractor.Extract(surface, data, methods);
  }
};

// Runs the jobs in parallel and keeps the items in job order.
std::vector<Item> RunJobs(const std::vector<Job>& jobs, int threads, const std::string& what) {
  std::vector<std::vector<Item>> out(jobs.size());
  std::vector<std::string> errors(jobs.size());
  ParallelFor(jobs.size(), threads, what, [&](size_t i) {
    try {
      out[i] = jobs[i]();
      return true;
    } catch (const std::exception& e) {
      errors[i] = e.what();
      return false;
    }
  });
  std::vector<Item> items;
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (!errors[i].empty()) {
      std::cerr << "textile-fusion-study: error: " << errors[i] << "\n";
      ++sample_errors;
      continue;
    }
    for (Item& item : out[i]) items.push_back(std::move(item));
  }
  return items;
}

std::vector<fs::path> SortedEntries(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// Calls fn(class folder, file, label) for every file of every class folder under root, in name
// order, adding the folders to set.classes.
void ForEachClassFile(const fs::path& root, Set& set,
                      const std::function<void(const fs::path&, const fs::path&, int)>& fn) {
  for (const fs::path& dir : SortedEntries(root)) {
    if (!fs::is_directory(dir)) continue;
    const int label = int(set.classes.size());
    set.classes.push_back(dir.filename().string());
    for (const fs::path& file : SortedEntries(dir)) fn(dir, file, label);
  }
}

// Rotated Brodatz (../shared/README.md): every D*/NAME.ANGLE.tiff cut into tiles of tile x tile;
// gallery = the 0 deg tiles, queries = every rotated tile, relevant = the texture's gallery
// tiles.
Set LoadBrodatz(const fs::path& root, int tile, const Featuriser& extractor, int threads) {
  Set set{"brodatz-rotated", {}, {}, false};
  const std::regex name(R"((.+)\.(\d{3})\.tiff?)");
  std::vector<Job> jobs;
  ForEachClassFile(root, set, [&](const fs::path& dir, const fs::path& file, int label) {
    std::smatch m;
    const std::string fname = file.filename().string();
    if (!std::regex_match(fname, m, name)) return;
    const bool rotated = std::stoi(m[2]) != 0;
    jobs.push_back([=, &extractor] {
      const std::string id = dir.filename().string() + "/" + file.stem().string();
      const Surface whole = photometric::SurfaceFromPath(file, id);
      std::vector<Item> tiles;
      for (int y = 0; y + tile <= whole.height_px(); y += tile) {
        for (int x = 0; x + tile <= whole.width(); x += tile) {
          Surface s;
          s.id = id + "/" + std::to_string(y / tile) + "_" + std::to_string(x / tile);
          const cv::Rect roi(x, y, tile, tile);
          s.albedo = whole.albedo(roi).clone();
          s.mask = whole.mask(roi).clone();
          tiles.push_back({s.id, label, !rotated, rotated, extractor(s)});
        }
      }
      if (tiles.empty()) throw SampleError(id, "smaller than one tile");
      return tiles;
    });
  });
  set.items = RunJobs(jobs, threads, "brodatz images");
  return set;
}

// A folder of class folders of images (KTH-TIPS): all against all.
Set LoadClassFolders(const std::string& name, const fs::path& root, const Featuriser& extractor,
                     int threads) {
  Set set{name, {}, {}, true};
  std::vector<Job> jobs;
  ForEachClassFile(root, set, [&](const fs::path& dir, const fs::path& file, int label) {
    if (!io::IsImageFile(file)) return;
    jobs.push_back([=, &extractor] {
      const std::string id = dir.filename().string() + "/" + file.stem().string();
      return std::vector<Item>{
          {id, label, true, true, extractor(photometric::SurfaceFromPath(file, id))}};
    });
  });
  set.items = RunJobs(jobs, threads, name + " images");
  return set;
}

// A manifest with class labels: all against all.
Set LoadCatalogue(const fs::path& manifest, bool allow_outside_root,
                  const photometric::ReconstructOptions& reconstruct,
                  const Featuriser& extractor, int threads) {
  io::CatalogueOptions options;
  options.allow_outside_root = allow_outside_root;
  const io::Catalogue catalogue = io::ReadCatalogue(manifest, options);
  for (const io::CatalogueIssue& issue : catalogue.issues) {
    std::cerr << "textile-fusion-study: " << manifest.string() << " line " << issue.line << ": "
              << issue.cause << "\n";
    ++sample_errors;
  }
  // Named by its folder (DIR/manifest.jsonl) or else by the file's stem.
  const std::string name = manifest.filename() == "manifest.jsonl"
                               ? fs::absolute(manifest).parent_path().filename().string()
                               : manifest.stem().string();
  Set set{name, {}, {}, true};
  std::map<std::string, int> labels;
  std::vector<Job> jobs;
  for (const io::CatalogueEntry& entry : catalogue.entries) {
    if (entry.class_name.empty()) {
      std::cerr << "textile-fusion-study: error: sample '" << entry.id
                << "': no class in the manifest (needed to judge rankings)\n";
      ++sample_errors;
      continue;
    }
    const auto [it, added] = labels.emplace(entry.class_name, int(set.classes.size()));
    if (added) set.classes.push_back(entry.class_name);
    const int label = it->second;
    jobs.push_back([=, &extractor] {
      return std::vector<Item>{{entry.id, label, true, true,
                                extractor(photometric::SurfaceFromPath(entry.path, entry.id,
                                                                       reconstruct))}};
    });
  }
  set.items = RunJobs(jobs, threads, set.name + " samples");
  return set;
}

// Distances of every query to every gallery item for each table (a stored table, or one
// passed through a transform), with the tables' scales over the gallery.
struct Matrices {
  std::vector<FusionEntry> tables;  // weight unused
  std::vector<int> queries, gallery;  // item indices
  std::vector<int> query_in_gallery;  // gallery position of each query, or -1
  std::vector<int> gallery_labels;
  std::vector<std::vector<double>> d;  // [table][q * G + g]
  std::vector<double> median_scale, mean_scale;

  std::optional<int> Find(const FusionEntry& e) const {
    for (int t = 0; t < int(tables.size()); ++t)
      if (query::TableName(tables[t]) == query::TableName(e)) return t;
    return std::nullopt;
  }
};

// `only`: the table names to compute (empty: every table).
Matrices ComputeMatrices(const Set& set, bool with_transforms, const std::set<std::string>& only,
                         int threads) {
  Matrices m;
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
    ParallelFor(Q, threads, set.name + " " + name + " queries", [&](size_t q) {
      const FeatureVector& a = table[m.queries[q]];
      for (size_t g = 0; g < G; ++g)
        m.d[t][q * G + g] = features::OffsetInvariantDistance(a, table[m.gallery[g]]).distance;
      return true;
    });
    std::vector<const FeatureVector*> stored;
    for (int g : m.gallery) stored.push_back(&table[g]);
    m.median_scale.push_back(query::DistanceScale(stored));
    const std::vector<double> sample = query::SampledPairDistances(stored);
    m.mean_scale.push_back(
        sample.empty() ? 1 : std::accumulate(sample.begin(), sample.end(), 0.0) / sample.size());
  }
  return m;
}

// A fusion table resolved on a set's tables; nullopt when one is missing (e.g. normal data on
// a set of plain images).
using Combination = std::vector<std::pair<int, double>>;  // (table, weight)

std::optional<Combination> Resolve(const Matrices& m, std::span<const FusionEntry> entries) {
  Combination c;
  for (const FusionEntry& e : entries) {
    const std::optional<int> t = m.Find(e);
    if (!t) return std::nullopt;
    c.push_back({*t, e.weight});
  }
  return c;
}

std::vector<FusionEntry> Entries(const Matrices& m, const Combination& c) {
  std::vector<FusionEntry> out;
  for (const auto& [t, w] : c) {
    FusionEntry e = m.tables[t];
    e.weight = w;
    out.push_back(e);
  }
  return out;
}

std::vector<query::JudgedRanking> Rank(const Set& set, const Matrices& m, const Combination& c,
                                       const std::vector<double>& scales) {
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

double MeanAp(const Set& set, const Matrices& m, const Combination& c,
              const std::vector<double>& scales) {
  return query::Score(Rank(set, m, c, scales)).map;
}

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

// The rule for choosing weights on one set: from nothing (or `start`), add one unit of weight
// to the table that raises mAP most, until a step gains less than min_gain or max_units are
// spent; weights are small integers and few tables are non-zero. `pool`: the tables it may use.
Combination GreedySelect(const Set& set, const Matrices& m, Combination best,
                         const std::vector<int>& pool, int max_units, double min_gain) {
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
  }
  return best;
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"P@1 and mAP of every table, its transforms and fused rankings (textile-fusion-study)"};
  std::string brodatz, kth, out_json, greedy_start;
  std::vector<std::string> catalogues, fuse_texts, greedy_exclude;
  int tile = 128, threads = 0, max_units = 4;
  double min_gain = 0.002;
  bool no_window = false, no_transforms = false, allow_outside_root = false;
  app.add_option("--brodatz", brodatz, "rotated Brodatz directory (D*/NAME.ANGLE.tiff)");
  app.add_option("--kth", kth, "KTH-TIPS directory (CLASS/*.png), all against all");
  app.add_option("--catalogue", catalogues, "manifest.jsonl with classes, all against all");
  app.add_flag("--allow-outside-root", allow_outside_root,
               "accept manifest paths outside the manifest's directory");
  app.add_option("--tile", tile, "Brodatz tile side in pixels")->capture_default_str();
  app.add_option("--threads", threads, "worker threads (0: all cores)");
  app.add_option("--fuse", fuse_texts, "also score TABLE[:WEIGHT],... (e.g. gabor/albedo,ring/albedo~centred:2)");
  app.add_option("--greedy-units", max_units, "weight selection: most units of weight")
      ->capture_default_str();
  app.add_option("--greedy-min-gain", min_gain, "weight selection: least mAP gain per unit")
      ->capture_default_str();
  app.add_option("--greedy-start", greedy_start, "weight selection: start from this fusion");
  app.add_option("--greedy-exclude", greedy_exclude, "weight selection: leave these methods out");
  std::string only_text;
  app.add_option("--tables", only_text,
                 "compute only these tables (comma-separated names, or 'defaults': the tables of "
                 "the two defaults and of --fuse)");
  app.add_flag("--no-transforms", no_transforms, "stored tables only (no centred / sqrt tables)");
  app.add_flag("--no-window", no_window, "no circular window before the FFT (thesis)");
  app.add_option("--json", out_json, "write every figure as JSON to this file");
  photometric::ReconstructOptions reconstruct;  // for photometric directories in --catalogue
  tools::AddReconstructFlags(app, &reconstruct);
  CLI11_PARSE(app, argc, argv);
  if (brodatz.empty() && kth.empty() && catalogues.empty()) {
    std::cerr << app.help();
    return 2;
  }
  std::vector<std::vector<FusionEntry>> fuse;
  std::vector<FusionEntry> start;
  std::vector<Method> excluded;
  try {
    for (const std::string& text : fuse_texts) fuse.push_back(query::ParseFusion(text));
    if (!greedy_start.empty()) start = query::ParseFusion(greedy_start);
    for (const std::string& name : greedy_exclude) excluded.push_back(features::ParseMethod(name));
  } catch (const std::exception& e) {
    std::cerr << "textile-fusion-study: " << e.what() << "\n";
    return 2;
  }
  std::set<std::string> only;
  if (only_text == "defaults") {
    for (auto defaults : {query::DefaultAlbedoFusion(), query::DefaultPhotometricFusion()})
      for (const FusionEntry& e : defaults) only.insert(query::TableName(e));
    for (const auto& f : fuse)
      for (const FusionEntry& e : f) only.insert(query::TableName(e));
  } else if (!only_text.empty()) {
    try {
      for (const FusionEntry& e : query::ParseFusion(only_text)) only.insert(query::TableName(e));
    } catch (const std::exception& e) {
      std::cerr << "textile-fusion-study: --tables: " << e.what() << "\n";
      return 2;
    }
  }
  // Deterministic FFT plans (as textile-index): the planner stops after its ESTIMATE pass, so
  // figures repeat bit for bit and the many image sizes of KTH-TIPS do not each cost a
  // second of FFTW_MEASURE planning.
  fftw_set_timelimit(0);
  threads = threads > 0 ? threads : std::max(1, int(std::thread::hardware_concurrency()));
  features::ExtractorOptions options;
  if (no_window) options.window = features::Window::kNone;
  Featuriser extractor{features::FeatureExtractor(options)};
  if (!only.empty()) {
    extractor.methods.clear();
    for (Method method : features::kAllMethods)
      for (const std::string& name : only)
        if (name.starts_with(features::ToString(method) + "/") &&
            std::find(extractor.methods.begin(), extractor.methods.end(), method) ==
                extractor.methods.end())
          extractor.methods.push_back(method);
  }

  std::vector<Study> studies;
  try {
    std::vector<Set> sets;
    if (!brodatz.empty()) sets.push_back(LoadBrodatz(brodatz, tile, extractor, threads));
    if (!kth.empty()) sets.push_back(LoadClassFolders("kth-tips", kth, extractor, threads));
    for (const std::string& c : catalogues)
      sets.push_back(LoadCatalogue(c, allow_outside_root, reconstruct, extractor, threads));
    for (Set& set : sets) {
      Study s;
      s.m = ComputeMatrices(set, !no_transforms, only, threads);
      s.set = std::move(set);
      studies.push_back(std::move(s));
    }
  } catch (const std::exception& e) {
    std::cerr << "textile-fusion-study: " << e.what() << "\n";
    return 2;
  }

  std::vector<std::pair<std::string, std::vector<FusionEntry>>> chosen;  // (set, greedy choice)
  for (Study& s : studies) {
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
    for (bool mean : {false, true}) {
      AddFused(s, "default_albedo", query::DefaultAlbedoFusion(), mean);
      AddFused(s, "default_photometric", query::DefaultPhotometricFusion(), mean);
    }
    for (size_t k = 0; k < fuse.size(); ++k) AddFused(s, "fuse" + std::to_string(k + 1), fuse[k]);
    // The weight-selection rule on this set's pool (every table unless its method is excluded).
    std::vector<int> pool;
    for (int t = 0; t < int(m.tables.size()); ++t)
      if (std::find(excluded.begin(), excluded.end(), m.tables[t].method) == excluded.end())
        pool.push_back(t);
    if (max_units <= 0) continue;
    const std::optional<Combination> from = Resolve(m, start);
    if (!from) {
      std::cerr << "textile-fusion-study: " << s.set.name << ": --greedy-start names a table "
                << "it lacks; selection starts from nothing\n";
    }
    const std::vector<FusionEntry> g = Entries(
        m, GreedySelect(s.set, m, from.value_or(Combination{}), pool, max_units, min_gain));
    AddFused(s, "chosen_on:" + s.set.name, g);
    chosen.push_back({s.set.name, g});
  }
  // Each set's choice checked on every other set.
  for (Study& s : studies)
    for (const auto& [from, entries] : chosen)
      if (from != s.set.name) AddFused(s, "chosen_on:" + from, entries);

  if (!out_json.empty()) {
    json out = {{"default_albedo", query::ToString(query::DefaultAlbedoFusion())},
                {"default_photometric", query::ToString(query::DefaultPhotometricFusion())},
                {"sets", json::array()}};
    for (const Study& s : studies) out["sets"].push_back(s.result);
    std::ofstream f(out_json);
    f << out.dump(1) << "\n";
    if (!f) {
      std::cerr << "textile-fusion-study: cannot write " << out_json << "\n";
      return 2;
    }
  }
  if (sample_errors > 0) {
    std::cerr << "textile-fusion-study: " << sample_errors << " samples left out (errors above)\n";
    return 1;
  }
  return 0;
}
