// textile-eval: speed against accuracy, and where methods fail (docs/evaluation.md).
// Runs the experiments with the project's own code (features::FeatureExtractor, photometric
// stereo and integration, the fused rankings of query/fusion_defaults) and writes a report a
// user reads to choose settings: DIR/report.md with its PNG charts (gnuplot), the numbers in
// DIR/results.json and CSV files beside every chart.
//
//   textile-eval --out DIR [--quick] [--brodatz DIR] [--kth DIR] [--diligent DIR]
//                [--catalogue MANIFEST]... [--seed N] [--threads N] [--every N]
//   textile-eval --write-sets DIR [--brodatz DIR] [--kth DIR] [--catalogue MANIFEST]... [--every N]
//       the real sets as files to replay through the query service (eval::WriteReplaySet)
#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <fftw3.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "indexer/core/gnuplot_chart.h"
#include "indexer/features/method_registry.h"
#include "indexer/tools/reconstruct_flags.h"
#include "query/eval/curve_analysis.h"
#include "query/eval/labelled_set.h"
#include "query/eval/photometric_sweeps.h"
#include "query/eval/report_charts.h"
#include "query/eval/retrieval_study.h"
#include "query/ranking/fusion_defaults.h"

namespace fs = std::filesystem;
using namespace textile;
using eval::Cost;
using eval::RankingRow;
using eval::SetEvaluation;
using eval::Sweep;
using features::Method;
using nlohmann::json;
using query::FusionEntry;

namespace {

std::string Fixed(double v, int decimals = 3) {
  if (!std::isfinite(v)) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

std::string Machine() {
  utsname u{};
  uname(&u);
  std::string model = "unknown CPU";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);)
    if (line.starts_with("model name")) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  std::ifstream loadavg("/proc/loadavg");
  std::string a, b, c;
  loadavg >> a >> b >> c;
  return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, " +
         u.sysname + " " + u.release + " (load average at the start " + a + " " + b + " " + c + ")";
}

// The Table 11 ranking of the thesis (docs/design.md, "Evaluation"): ranks 1-5 and 10 per data type.
const std::map<std::string, std::map<int, std::string>> kThesisTable11 = {
    {"albedo", {{1, "histogram"}, {2, "ring"}, {3, "combined"}, {4, "gabor"}, {5, "schmid"},
                {10, "polarogram"}}},
    {"normal", {{1, "gabor"}, {2, "ring"}, {3, "combined"}, {4, "wedge"}, {5, "polarogram"},
                {10, "leung_malik"}}},
    {"gradient", {{1, "histogram"}, {2, "ring"}, {3, "gabor"}, {4, "combined"}, {5, "wedge"},
                  {10, "leung_malik"}}},
};

// Stored tables of one data type, best first by mAP (ties by P@1, then name).
std::vector<const RankingRow*> RankByData(const SetEvaluation& e, const std::string& data) {
  std::vector<const RankingRow*> rows;
  for (const RankingRow& r : e.rows)
    if (r.method != "fused" && r.data == data) rows.push_back(&r);
  std::stable_sort(rows.begin(), rows.end(), [](const RankingRow* a, const RankingRow* b) {
    if (a->map != b->map) return a->map > b->map;
    if (a->p_at_1 != b->p_at_1) return a->p_at_1 > b->p_at_1;
    return a->method < b->method;
  });
  return rows;
}

// The default fusion's first k tables, and the greedy fusion rule of the defaults
// (docs/evaluation.md) run on this set: one fused row per unit of weight added, so the Pareto charts show
// what each added table buys.
void AddGreedyRows(const eval::LabelledSet& set, SetEvaluation* e, int max_units) {
  const eval::DistanceMatrices& m = e->matrices;
  std::vector<int> pool;
  for (int t = 0; t < int(m.tables.size()); ++t)
    if (m.tables[t].method != Method::kPolarogram && m.tables[t].method != Method::kCombined)
      pool.push_back(t);
  std::vector<eval::Combination> steps;
  eval::GreedySelect(set, m, {}, pool, max_units, 0.002, &steps);
  // The default without its last tables: what each of its tables adds here.
  const std::vector<FusionEntry> fused = eval::SetDefaultFusion(set);
  for (size_t k = 2; k < fused.size(); ++k) {
    RankingRow row = eval::ScoreFusion(set, *e, std::span(fused).first(k), false);
    row.data = "default-prefix";
    e->rows.push_back(row);
  }
  for (const eval::Combination& c : steps) {
    const std::vector<FusionEntry> entries = eval::Entries(m, c);
    if (entries.size() < 2) continue;  // one table: already a stored-table row
    RankingRow row = eval::ScoreFusion(set, *e, entries, false);
    row.data = "greedy";
    e->rows.push_back(row);
  }
}

struct Report {
  std::ostringstream md;
  json results{{"retrieval", json::array()}, {"photometric", json::array()}};
  json speed = json::array();  // speed_accuracy.json
  std::ofstream speed_csv;
  fs::path dir;

  void Image(const std::string& png, const std::string& alt) {
    md << "![" << alt << "](" << png << ")\n\n";
  }
};

void RetrievalTable(Report& r, const SetEvaluation& e) {
  r.md << "| ranking | data | P@1 | mAP | extract ms | query ms | vector bytes |\n"
          "|---|---|---|---|---|---|---|\n";
  for (const RankingRow& row : e.rows)
    r.md << "| `" << row.table << "` | " << row.data << " | " << Fixed(row.p_at_1) << " | "
         << Fixed(row.map) << " | " << Fixed(row.extract_ms, 2) << " | " << Fixed(row.query_ms, 3)
         << " | " << row.vector_bytes << " |\n";
  r.md << "\n";
}

// Speed against accuracy of one set: the three charts, the front, the CSV / JSON rows and the
// smallest configuration within 1 % of the best mAP.
void SpeedSection(Report& r, const SetEvaluation& e) {
  r.md << "#### " << e.set << ": speed against accuracy\n\n";
  for (Cost cost : {Cost::kExtractMs, Cost::kQueryMs, Cost::kVectorBytes}) {
    std::vector<int> front;
    const std::string png = eval::WriteSpeedAccuracyChart(e, cost, r.dir, &front);
    r.Image(png, e.set + " mAP against " + eval::ToString(cost));
    r.md << "Pareto front (" << eval::ToString(cost) << "): ";
    for (size_t k = 0; k < front.size(); ++k)
      r.md << (k ? ", " : "") << "`" << e.rows[front[k]].table << "` ("
           << Fixed(eval::CostOf(e.rows[front[k]], cost), cost == Cost::kVectorBytes ? 0 : 3)
           << ", mAP " << Fixed(e.rows[front[k]].map) << ")";
    r.md << "\n\n";
    std::set<int> on(front.begin(), front.end());
    for (int i = 0; i < int(e.rows.size()); ++i) {
      const RankingRow& row = e.rows[i];
      json j = eval::RowJson(row);
      j["cost"] = eval::ToString(cost);
      j["pareto"] = bool(on.count(i));
      r.speed.push_back(j);
      r.speed_csv << row.set << "," << row.method << "," << row.data << ",\"" << row.table
                  << "\"," << eval::ToString(cost) << "," << eval::CostOf(row, cost) << ","
                  << row.map << "," << row.p_at_1 << "," << (on.count(i) ? 1 : 0) << "\n";
    }
  }
  std::vector<double> bytes, ms, map;
  for (const RankingRow& row : e.rows) {
    bytes.push_back(row.vector_bytes);
    ms.push_back(row.extract_ms + row.query_ms);
    map.push_back(row.map);
  }
  const int best = int(std::max_element(map.begin(), map.end()) - map.begin());
  const int by_bytes = eval::CheapestWithin(bytes, map, 0.01);
  const int by_ms = eval::CheapestWithin(ms, map, 0.01);
  r.md << "Best mAP " << Fixed(map[best]) << " (`" << e.rows[best].table << "`, "
       << e.rows[best].vector_bytes << " bytes). **Within 1 % of it**, fewest vector bytes: `"
       << e.rows[by_bytes].table << "` (mAP " << Fixed(map[by_bytes]) << ", "
       << e.rows[by_bytes].vector_bytes << " bytes); least CPU (extract + query): `"
       << e.rows[by_ms].table << "` (mAP " << Fixed(map[by_ms]) << ", " << Fixed(ms[by_ms], 2)
       << " ms).\n\n";
  r.results["smallest_within_1pct"].push_back({{"set", e.set},
                                               {"best", eval::RowJson(e.rows[best])},
                                               {"fewest_bytes", eval::RowJson(e.rows[by_bytes])},
                                               {"least_cpu", eval::RowJson(e.rows[by_ms])}});
}

void SweepSection(Report& r, const Sweep& sweep, int max_curves, bool table = true) {
  const std::vector<std::string> files = eval::WriteSweep(sweep, r.dir, max_curves);
  r.md << "#### " << sweep.title << "\n\n";
  r.Image(files[0], sweep.title);
  r.results["stability"].push_back(eval::SweepJson(sweep));
  if (!table) {
    r.md << "Numbers: `" << files[1] << "`; breaking points in the table below.\n\n";
    return;
  }
  r.md << "Breaking point: where the " << sweep.rule.Describe() << " against the reference "
       << sweep.x_label << " = " << Fixed(sweep.x[sweep.reference], 2) << " (numbers: `"
       << files[1] << "`).\n\n| curve | at reference | break below | break above |\n|---|---|---|---|\n";
  for (const eval::SweepCurve& c : sweep.curves)
    r.md << "| " << c.name << " | " << Fixed(c.y[sweep.reference]) << " | "
         << (sweep.search_below ? eval::DescribeBreak(c.below, sweep, false) : "-") << " | "
         << (sweep.search_above ? eval::DescribeBreak(c.above, sweep, true) : "-") << " |\n";
  if (!sweep.aux.empty()) {
    r.md << "\n" << sweep.aux_label << " by " << sweep.x_label << ": ";
    for (size_t i = 0; i < sweep.x.size(); ++i)
      r.md << (i ? ", " : "") << Fixed(sweep.x[i], 2) << ": " << Fixed(sweep.aux[i], 1);
    r.md << "\n";
  }
  r.md << "\n";
}

// One table of every curve's breaking points over several sweeps of the same curves.
void BreakTable(Report& r, const std::vector<Sweep>& sweeps) {
  if (sweeps.empty()) return;
  r.md << "Breaking points (where the " << sweeps[0].rule.Describe()
       << " against the reference; \"holds\": not within the sweep; mAP at the reference in "
          "brackets):\n\n| ranking";
  for (const Sweep& s : sweeps)
    r.md << " | " << s.id.substr(s.id.find('_') + 1) << " (ref " << Fixed(s.x[s.reference], 2) << ")";
  r.md << " |\n|---";
  for (size_t i = 0; i < sweeps.size(); ++i) r.md << "|---";
  r.md << "|\n";
  for (size_t c = 0; c < sweeps[0].curves.size(); ++c) {
    r.md << "| " << sweeps[0].curves[c].name;
    for (const Sweep& s : sweeps) {
      const eval::SweepCurve& curve = s.curves[c];
      std::vector<std::string> parts;
      for (const auto& [search, point, side] :
           {std::tuple{s.search_below, &curve.below, "< "}, std::tuple{s.search_above, &curve.above, "> "}})
        if (search && *point) parts.push_back(side + eval::DescribeBreak(*point, s, side[0] == '>'));
      std::string cell = parts.empty() ? "holds" : parts[0];
      if (parts.size() > 1) cell += ", " + parts[1];
      r.md << " | " << cell << " (" << Fixed(curve.y[s.reference], 2) << ")";
    }
    r.md << " |\n";
  }
  r.md << "\n";
}

void AddRows(Report& r, const SetEvaluation& e) {
  for (const RankingRow& row : e.rows) r.results["retrieval"].push_back(eval::RowJson(row));
}

// What a run does, from the command line.
struct EvalOptions {
  std::string out_dir, brodatz, kth, diligent, write_sets;
  std::vector<std::string> catalogues;
  bool quick = false, skip_synthetic = false;
  uint64_t seed = 1;
  int threads = 0, every = 1, thesis_size = 512, thesis_textiles = 20, sweep_size = 128,
      sweep_classes = 20, timed_items = 8;
  photometric::ReconstructOptions reconstruct;  // photometric directories of --catalogue
  std::string command;                          // as the report quotes it

  // Empty when the options can run; otherwise what is wrong, naming the flag.
  std::string Check() const {
    if (out_dir.empty() && write_sets.empty()) return "--out DIR (or --write-sets DIR) is required";
    using Flags = std::initializer_list<std::pair<int, const char*>>;
    for (const auto& [value, flag] : Flags{{thesis_size, "--thesis-size"},
                                           {thesis_textiles, "--thesis-textiles"},
                                           {sweep_size, "--sweep-size"},
                                           {sweep_classes, "--sweep-classes"},
                                           {every, "--every"}})
      if (value <= 0) return std::string(flag) + " must be positive, not " + std::to_string(value);
    for (const auto& [value, flag] : Flags{{threads, "--threads"}, {timed_items, "--timed-items"}})
      if (value < 0) return std::string(flag) + " must be >= 0, not " + std::to_string(value);
    return "";
  }

  // --quick's caps on the sizes, and --threads 0 as one per core.
  void Resolve() {
    if (quick) {
      thesis_size = std::min(thesis_size, 128);
      thesis_textiles = std::min(thesis_textiles, 8);
      sweep_size = std::min(sweep_size, 64);
      sweep_classes = std::min(sweep_classes, 8);
      timed_items = std::min(timed_items, 2);
    }
    threads = threads > 0 ? threads : std::max(1, int(std::thread::hardware_concurrency()));
  }
};

void AddFlags(CLI::App& app, EvalOptions* o) {
  auto* out_option =
      app.add_option("--out", o->out_dir, "output directory (report.md, *.png, *.csv, results.json)");
  app.add_option("--write-sets", o->write_sets,
                 "instead of a report: write the real sets' samples as the report reads them "
                 "(Brodatz tiles as PNG) with DIR/SET/gallery.jsonl and queries.jsonl, to index "
                 "and send with textile-index and textile-query (deploy/eval_query_check.sh)")
      ->excludes(out_option);
  app.add_flag("--quick", o->quick,
               "a short run: thesis experiment at 128 x 128 with 8 textiles, sweeps of 3 points "
               "at 64 x 64 with 8 classes, DiLiGenT with fewer light counts");
  app.add_option("--brodatz", o->brodatz, "rotated Brodatz folder (D*/NAME.ANGLE.tiff)");
  app.add_option("--kth", o->kth, "KTH-TIPS folder (CLASS/*.png), all against all");
  app.add_option("--diligent", o->diligent, "DiLiGenT folder (OBJECT/ with normal_gt.npy)");
  app.add_option("--catalogue", o->catalogues, "a manifest with class labels, all against all");
  app.add_option("--seed", o->seed, "seed of every synthetic capture")->capture_default_str();
  app.add_option("--threads", o->threads, "worker threads (0: one per core)")->capture_default_str();
  app.add_option("--every", o->every,
                 "subsample Brodatz and KTH-TIPS: every N-th file of each class folder (the "
                 "first always; the report says so)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--thesis-size", o->thesis_size, "side of the thesis experiment's captures (px)")
      ->capture_default_str();
  app.add_option("--thesis-textiles", o->thesis_textiles, "textiles of the thesis experiment")
      ->capture_default_str();
  app.add_option("--sweep-size", o->sweep_size, "side of the stability sweeps' captures (px)")
      ->capture_default_str();
  app.add_option("--sweep-classes", o->sweep_classes, "textiles of the retrieval sweeps")
      ->capture_default_str();
  app.add_option("--timed-items", o->timed_items,
                 "samples per set whose per-table extraction time is measured")
      ->capture_default_str();
  app.add_flag("--skip-synthetic", o->skip_synthetic,
               "only the real sets (no thesis experiment, no stability sweeps)");
  tools::AddReconstructFlags(app, &o->reconstruct);
}

// --write-sets: the real sets' samples as files to replay through the query service.
int WriteSets(const EvalOptions& o) {
  eval::Featuriser files_only{features::FeatureExtractor()};
  files_only.methods.clear();  // the samples are read as the report reads them, not featurised
  eval::LoadOptions load;
  load.threads = o.threads;
  load.every = o.every;
  load.reconstruct = o.reconstruct;
  try {
    std::vector<eval::LabelledSet> sets;
    if (!o.brodatz.empty()) {
      load.tiles_dir = fs::path(o.write_sets) / "brodatz-rotated";
      sets.push_back(eval::LoadBrodatz(o.brodatz, files_only, load));
      load.tiles_dir.clear();
    }
    if (!o.kth.empty()) sets.push_back(eval::LoadClassFolders("kth-tips", o.kth, files_only, load));
    for (const std::string& c : o.catalogues) sets.push_back(eval::LoadCatalogue(c, files_only, load));
    int failed = 0;
    for (const eval::LabelledSet& set : sets) {
      for (const std::string& e : set.errors) std::cerr << "textile-eval: left out: " << set.name << ": " << e << "\n";
      failed += int(set.errors.size());
      eval::WriteReplaySet(set, fs::path(o.write_sets) / set.name);
      std::printf("textile-eval: wrote %s/%s (%zu samples%s)\n", o.write_sets.c_str(),
                  set.name.c_str(), set.items.size(),
                  set.exclude_self ? ", all against all" : ", gallery and queries");
    }
    return failed ? 1 : 0;
  } catch (const std::exception& e) {
    std::cerr << "textile-eval: error: " << e.what() << "\n";
    return 1;
  }
}

// The extractor of every set. The defaults and their first k tables are timed as one
// extraction pass each (FFTs shared); other fusions (greedy rows) get the sum of their tables'
// own passes.
eval::Featuriser ReportFeaturiser() {
  eval::Featuriser featuriser{features::FeatureExtractor()};
  for (auto defaults : {query::DefaultAlbedoFusion(), query::DefaultPhotometricFusion()})
    for (size_t k = 2; k <= defaults.size(); ++k)
      for (const FusionEntry& e : defaults.first(k))
        featuriser.groups[eval::FusionGroupName(defaults.first(k))].push_back({e.data, e.method});
  return featuriser;
}

void HeaderSection(Report& r, const EvalOptions& o) {
  r.md << "# textile-eval report\n\n"
       << "Command: `" << o.command << "`  \nMachine: " << Machine()
       << "  \nSeed " << o.seed << (o.quick ? "; **--quick** (short run, fewer points)" : "")
       << (o.every > 1 ? "; real folder sets **subsampled**: every " + std::to_string(o.every) +
                             "-th file of each class folder (--every)"
                       : "")
       << ". Times are CPU ms of one thread (CLOCK_THREAD_CPUTIME_ID): extraction per sample "
          "for the ranking's tables, query = brute-force scan of the set's gallery with "
          "features::OffsetInvariantDistance; they do not include waiting for other processes.\n\n";
}

const char* const kThesisData[] = {"albedo", "normal", "gradient"};
using RankedByData = std::map<std::string, std::vector<const RankingRow*>>;

// Our ranking by mAP beside the thesis's Table 11, then where they differ beyond ties.
void ThesisRankingTable(Report& r, const RankedByData& ranked) {
  r.md << "Our ranking by mAP beside the thesis's Table 11 (thesis rank: its place in Table 11; "
          "only ranks 1-5 and 10 are given there):\n\n"
          "| rank | albedo (ours) | thesis | normal (ours) | thesis | gradient (ours) | thesis |\n"
          "|---|---|---|---|---|---|---|\n";
  for (int k = 0; k < 10; ++k) {
    r.md << "| " << k + 1;
    for (const char* data : kThesisData) {
      const auto& rows = ranked.at(data);
      const auto& table = kThesisTable11.at(data);
      auto it = table.find(k + 1);
      r.md << " | " << (k < int(rows.size()) ? rows[k]->method + " " + Fixed(rows[k]->map) : "")
           << " | " << (it == table.end() ? "" : it->second);
    }
    r.md << " |\n";
  }
  // Differences that are not ties: the thesis's method at rank k against our table at k.
  r.md << "\nWhere ours differs (a thesis rank whose method scores another mAP here than our "
          "table at that rank; tables of equal mAP are a tie, their order is not a finding):\n\n";
  for (const char* data : kThesisData) {
    const auto& rows = ranked.at(data);
    int ties = 0;
    for (const RankingRow* row : rows) ties += row->map == rows[0]->map;
    if (ties > 1)
      r.md << "- " << data << ": " << ties << " tables tie at the best mAP "
           << Fixed(rows[0]->map) << ".\n";
    for (const auto& [rank, method] : kThesisTable11.at(data)) {
      int ours = -1;
      for (int k = 0; k < int(rows.size()); ++k)
        if (rows[k]->method == method) ours = k + 1;
      if (ours < 0 || rank > int(rows.size()) || rows[ours - 1]->map == rows[rank - 1]->map)
        continue;
      r.md << "- " << data << " " << method << ": thesis rank " << rank << ", ours " << ours
           << " (mAP " << Fixed(rows[ours - 1]->map) << "; our rank " << rank << " is "
           << rows[rank - 1]->method << " at " << Fixed(rows[rank - 1]->map) << ").\n";
    }
  }
  r.md << "\n";
}

// The precision-recall curves of the best and the worst table of each data type and of the
// fused rankings (the greedy rows aside).
void ThesisCurves(Report& r, const SetEvaluation& e, const RankedByData& ranked) {
  std::vector<int> curve_rows;
  for (const char* data : kThesisData) {
    const auto& rows = ranked.at(data);
    if (rows.empty()) continue;  // the best and the worst table of each data type
    curve_rows.push_back(int(rows.front() - e.rows.data()));
    curve_rows.push_back(int(rows.back() - e.rows.data()));
  }
  for (int i = 0; i < int(e.rows.size()); ++i)
    if (e.rows[i].method == "fused" && e.rows[i].data != "greedy") curve_rows.push_back(i);
  for (const std::string& png : eval::WriteCurveCharts(e, curve_rows, r.dir))
    r.Image(png, "thesis curves");
}

// 1. The thesis experiment.
SetEvaluation ThesisSection(Report& r, const EvalOptions& o, const eval::Featuriser& featuriser,
                            std::vector<std::string>* problems) {
  eval::ThesisOptions thesis;
  thesis.seed = o.seed;
  thesis.textiles = o.thesis_textiles;
  thesis.size = o.thesis_size;
  thesis.threads = o.threads;
  thesis.timed_items = o.timed_items;
  std::vector<double> normal_error;
  const eval::LabelledSet set = eval::BuildThesisSet(thesis, featuriser, &normal_error);
  for (const std::string& e : set.errors) problems->push_back("thesis: " + e);
  SetEvaluation e = eval::EvaluateSet(set, o.threads, true);
  AddGreedyRows(set, &e, o.quick ? 2 : 4);
  double mean_error = 0;
  for (double v : normal_error) mean_error += v / normal_error.size();
  r.results["photometric"].push_back(
      {{"set", "thesis"}, {"object", "all captures"}, {"method", "robust"}, {"mean_deg", mean_error}});
  r.md << "## 1. The thesis experiment (docs/design.md)\n\n"
       << thesis.textiles << " synthetic textiles x " << thesis.orientations
       << " random orientations x " << thesis.lights << " lights (ring at slant 45 deg, "
       << "read noise 0.2 %, cast shadows) at " << thesis.size << " x " << thesis.size
       << ", reconstructed (robust PS = least squares with 3 lights, Frankot-Chellappa; "
          "mean normal error "
       << Fixed(mean_error, 2) << " deg, " << Fixed(e.reconstruct_ms, 0)
       << " ms per capture), every method on every data type, all against all ("
       << e.queries << " queries).\n\n";
  RankedByData ranked;
  // The thesis's ten methods only (lbp and clbp are not in Table 11).
  for (const char* data : kThesisData) {
    ranked[data] = RankByData(e, data);
    std::erase_if(ranked[data], [](const RankingRow* row) {
      return !features::Spec(features::ParseMethod(row->method)).in_combined;
    });
  }
  ThesisRankingTable(r, ranked);
  ThesisCurves(r, e, ranked);
  RetrievalTable(r, e);
  AddRows(r, e);
  return e;
}

// 2. Real sets: Brodatz, KTH-TIPS and the catalogues, each against its gallery.
void RealSetsSection(Report& r, const EvalOptions& o, const eval::Featuriser& featuriser,
                     std::vector<SetEvaluation>* evaluations, std::vector<std::string>* problems) {
  eval::LoadOptions load;
  load.threads = o.threads;
  load.timed_items = o.timed_items;
  load.reconstruct = o.reconstruct;
  load.every = o.every;
  std::vector<eval::LabelledSet> sets;
  if (!o.brodatz.empty()) sets.push_back(eval::LoadBrodatz(o.brodatz, featuriser, load));
  if (!o.kth.empty()) sets.push_back(eval::LoadClassFolders("kth-tips", o.kth, featuriser, load));
  for (const std::string& c : o.catalogues) sets.push_back(eval::LoadCatalogue(c, featuriser, load));
  if (!sets.empty()) r.md << "## 2. Real and labelled sets\n\n";
  for (const eval::LabelledSet& set : sets) {
    for (const std::string& e : set.errors) problems->push_back(set.name + ": " + e);
    SetEvaluation e = eval::EvaluateSet(set, o.threads, false);
    AddGreedyRows(set, &e, o.quick ? 2 : 4);
    r.md << "### " << set.name << "\n\n"
         << e.queries << " queries against a gallery of " << e.gallery << ", " << e.classes
         << " classes" << (set.exclude_self ? " (all against all, the query left out)" : "")
         << (set.errors.empty() ? "" : "; " + std::to_string(set.errors.size()) + " samples left out")
         << ". Fused rows: `fused` = the default for the set's data types "
            "(query::DefaultFusion), `default-prefix` = its first k tables, `greedy` = the "
            "defaults' selection rule run on this set, one row per unit of weight (an upper "
            "bound: chosen on the set it is scored on; its extraction time is the sum of its "
            "tables' separate passes, the others' one shared pass).\n\n";
    RetrievalTable(r, e);
    AddRows(r, e);
    evaluations->push_back(std::move(e));
  }
}

// 3 and 5. Speed against accuracy; the smallest configuration within 1 %.
void SpeedAccuracySection(Report& r, const std::vector<SetEvaluation>& evaluations) {
  r.md << "## 3. Speed against accuracy, and the smallest configuration within 1 %\n\n"
          "Every stored table and fused ranking of each set: mAP against extraction CPU ms per "
          "sample, query CPU ms at the set's gallery size and stored vector bytes (numbers: "
          "`speed_accuracy.csv`, `speed_accuracy.json`; `pareto` marks the front).\n\n";
  for (const SetEvaluation& e : evaluations) SpeedSection(r, e);
}

// 4. Stability, photometric stereo: ls and robust as one capture condition is swept.
void PhotometricStability(Report& r, const EvalOptions& o) {
  r.md << "## 4. Stability where methods fail\n\n"
          "Synthetic woven textiles (textile::synth) with one capture condition swept away "
          "from a nominal one; every point of a sweep uses the same textiles and noise seeds.\n\n"
          "### Photometric stereo\n\n"
          "Mean angular error of `ls` and `robust` against the ground-truth normals, mean over "
          "the textiles; nominal: 6 lights in a ring at slant 45 deg, read noise 0.2 %, cast "
          "shadows, Lambertian, calibrated. A refused capture (light matrix condition number "
          "above --max-condition) is a gap and marks the breaking point.\n\n";
  eval::PhotometricSweepOptions ps;
  ps.seed = o.seed;
  ps.size = o.sweep_size;
  ps.textiles = o.quick ? 2 : 3;
  ps.threads = o.threads;
  ps.quick = o.quick;
  for (const Sweep& s : eval::RunPhotometricSweeps(ps)) SweepSection(r, s, 0);
}

// 4. Stability, integration: fc against dct on periodic and non-periodic surfaces.
void IntegrationStability(Report& r, const EvalOptions& o) {
  const eval::IntegrationResult integration =
      eval::RunIntegrationStudy(o.seed, o.sweep_size * 2, o.quick ? 2 : 3, o.quick, o.threads);
  r.md << "### Integration: fc against dct on periodic and non-periodic surfaces\n\n"
       << "Exact gradients of the synthetic height fields integrated by Frankot-Chellappa "
          "(periodic boundary) and the DCT Poisson solver (Neumann boundary); height RMSE "
          "against the ground truth (both zero-mean; relief std "
       << Fixed(integration.relief_std, 2) << " px). At 0 deg the weave is fitted to the "
          "tile (periodic); rotated tiles are not periodic. Rotation 0 with spacings not "
          "fitted to the tile: fc "
       << Fixed(integration.fc_unfitted) << ", dct " << Fixed(integration.dct_unfitted)
       << " px. CPU per integration at " << o.sweep_size * 2 << " x " << o.sweep_size * 2
       << ": fc " << Fixed(integration.fc_ms, 2) << " ms, dct " << Fixed(integration.dct_ms, 2)
       << " ms.\n\n";
  SweepSection(r, integration.sweep, 0);
  r.results["integration"] = {{"fc_unfitted_rmse_px", integration.fc_unfitted},
                              {"dct_unfitted_rmse_px", integration.dct_unfitted},
                              {"relief_std_px", integration.relief_std},
                              {"fc_ms", integration.fc_ms},
                              {"dct_ms", integration.dct_ms}};
}

// 4. Stability, retrieval: every table's mAP as one condition of the query captures changes.
void RetrievalStability(Report& r, const EvalOptions& o, const eval::Featuriser& featuriser) {
  r.md << "### Retrieval\n\n"
          "mAP of every stored table and of the photometric default (`fused`) as one "
          "condition of the query captures changes, the gallery fixed (per textile a "
          "capture at 0 deg and one at a random rotation; 4 lights at slant 45, read noise "
          "0.2 %), reconstructed with robust PS and fc. The charts draw the 8 curves with the "
          "best mean mAP and the fused one; the tables and CSV files hold every table.\n\n";
  eval::RetrievalSweepOptions rs;
  rs.seed = o.seed;
  rs.size = o.sweep_size;
  rs.classes = o.sweep_classes;
  rs.threads = o.threads;
  rs.quick = o.quick;
  const std::vector<Sweep> retrieval = eval::RunRetrievalSweeps(rs, featuriser);
  for (const Sweep& s : retrieval) SweepSection(r, s, 9, false);
  BreakTable(r, retrieval);
}

// How few lights: the fewest whose error is within 1 % of each curve's best (lower is better,
// so the rule is error <= 1.01 x best).
void FewestLights(Report& r, const std::map<std::string, ChartSeries>& series) {
  r.md << "\nFewest lights within 1 % of the best error of each object and method: ";
  bool first = true;
  for (const auto& [name, s] : series) {
    const double best = *std::min_element(s.y.begin(), s.y.end());
    int fewest = -1;
    for (size_t i = 0; i < s.x.size(); ++i)
      if (s.y[i] <= 1.01 * best && (fewest < 0 || s.x[i] < fewest)) fewest = int(s.x[i]);
    r.md << (first ? "" : "; ") << name << " " << fewest << " (best " << Fixed(best, 2) << " deg)";
    r.results["fewest_lights_within_1pct"].push_back(
        {{"set", "diligent"}, {"curve", name}, {"lights", fewest}, {"best_deg", best}});
    first = false;
  }
  r.md << ".\n";
}

// DiLiGenT: angular error per object and light count against the published baselines.
void DiligentSection(Report& r, const EvalOptions& o) {
  const std::vector<int> counts =
      o.quick ? std::vector<int>{4, 12} : std::vector<int>{3, 4, 6, 8, 12, 16, 24, 48};
  const std::vector<eval::DiligentResult> results = eval::RunDiligent(o.diligent, counts, o.threads);
  r.md << "## DiLiGenT: angular error per object against the published baselines\n\n"
          "Mean angular error over the object mask, luminance, divided by the light "
          "intensities (textile's photometric stereo). Published: Woodham least squares "
          "ball 4.10, cat 8.41 deg (DiLiGenT, Shi et al. 2016); public robust PS (Matsushita "
          "et al., Python, defaults) measured on the same input: L1 ball 2.48 / cat 7.12, "
          "sparse Bayesian learning 2.30 / 7.04.\n\n"
          "| object | method | lights | mean error (deg) | solve CPU ms |\n|---|---|---|---|---|\n";
  Chart chart{"DiLiGenT: mean angular error against lights (evenly spread subsets)",
              "lights (count, log scale)", "mean angular error (deg)", true};
  std::map<std::string, ChartSeries> series;
  for (const eval::DiligentResult& d : results) {
    r.md << "| " << d.object << " | " << d.method << " | " << d.lights << " | "
         << Fixed(d.mean_deg, 2) << " | " << Fixed(d.solve_ms, 0) << " |\n";
    r.results["photometric"].push_back({{"set", "diligent"}, {"object", d.object},
                                        {"method", d.method}, {"lights", d.lights},
                                        {"mean_deg", d.mean_deg}, {"solve_ms", d.solve_ms}});
    ChartSeries& s = series[d.object + " " + d.method];
    s.name = d.object + " " + d.method;
    s.x.push_back(d.lights);
    s.y.push_back(d.mean_deg);
  }
  for (auto& [name, s] : series) chart.series.push_back(s);
  FewestLights(r, series);
  WriteChart(chart, r.dir / "diligent_lights.png");
  r.md << "\n";
  r.Image("diligent_lights.png", "DiLiGenT error against lights");
}

// What was left out, the wall time, and the report's files.
void FinishReport(Report& r, const EvalOptions& o, const std::vector<std::string>& problems,
                  std::chrono::steady_clock::time_point started) {
  r.md << "## Left out\n\n";
  if (problems.empty()) r.md << "Nothing: every sample was read and featurised.\n";
  for (const std::string& p : problems) r.md << "- " << p << "\n";
  const double minutes =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() / 60;
  r.md << "\nWall time " << Fixed(minutes, 1) << " min.\n";
  r.results["command"] = o.command;
  r.results["seed"] = o.seed;
  std::ofstream(r.dir / "results.json") << r.results.dump(1) << "\n";
  std::ofstream(r.dir / "speed_accuracy.json") << r.speed.dump(1) << "\n";
  std::ofstream(r.dir / "report.md") << r.md.str();
}

// The report, section by section; `problems`: samples left out, sets that failed.
void WriteReport(const EvalOptions& o, std::chrono::steady_clock::time_point started,
                 std::vector<std::string>* problems) {
  Report r;
  r.dir = o.out_dir;
  fs::create_directories(r.dir);
  r.speed_csv.open(r.dir / "speed_accuracy.csv");
  r.speed_csv << "set,method,data,table,cost,cost_value,map,p_at_1,pareto\n";
  const eval::Featuriser featuriser = ReportFeaturiser();
  HeaderSection(r, o);
  std::vector<SetEvaluation> evaluations;
  if (!o.skip_synthetic) evaluations.push_back(ThesisSection(r, o, featuriser, problems));
  RealSetsSection(r, o, featuriser, &evaluations, problems);
  SpeedAccuracySection(r, evaluations);
  if (!o.skip_synthetic) {
    PhotometricStability(r, o);
    IntegrationStability(r, o);
    RetrievalStability(r, o, featuriser);
  }
  if (!o.diligent.empty()) DiligentSection(r, o);
  FinishReport(r, o, *problems, started);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"textile-eval: speed against accuracy and stability of the project's methods; "
               "writes DIR/report.md, its PNG charts and DIR/results.json"};
  EvalOptions options;
  AddFlags(app, &options);
  CLI11_PARSE(app, argc, argv);
  if (const std::string bad = options.Check(); !bad.empty()) {
    std::cerr << "textile-eval: " << bad << "\n";
    return 2;
  }
  options.Resolve();
  for (int i = 0; i < argc; ++i) options.command += (i ? " " : "") + std::string(argv[i]);
  const auto started = std::chrono::steady_clock::now();
  fftw_set_timelimit(0);  // deterministic ESTIMATE plans, as textile-index
  cv::setNumThreads(1);   // OpenCV inline: the per-thread CPU timings hold
  if (!options.write_sets.empty()) return WriteSets(options);

  std::vector<std::string> problems;  // samples left out, sets that failed
  try {
    WriteReport(options, started, &problems);
  } catch (const std::exception& e) {
    std::cerr << "textile-eval: error: " << e.what() << "\n";
    return 1;
  }
  for (const std::string& p : problems) std::cerr << "textile-eval: left out: " << p << "\n";
  std::printf("textile-eval: wrote %s/report.md, results.json and its charts\n",
              options.out_dir.c_str());
  return problems.empty() ? 0 : 1;
}
