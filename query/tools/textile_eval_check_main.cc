// textile-eval-check: scores the rankings textile-query --json printed and compares them with a
// textile-eval report's results.json (docs/evaluation.md; deploy/eval_query_check.sh runs it
// for every set the report has, against a store built by textile-index and served by
// textile-query-server).
//
//   textile-eval-check plan --results FILE --set NAME [--all]    rankings to replay, one per
//       line: TABLE<TAB>textile-query arguments (none: the default fused ranking)
//   textile-eval-check tables --results FILE --set NAME [--all]  the tables the server needs
//   textile-eval-check score --gallery MANIFEST --queries MANIFEST --rankings FILE
//       [--exclude-self] [--results FILE --set NAME --table TABLE] [--tolerance X]
//       prints the scores (and the report's, and their difference); exit 1 when they differ
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "query/eval/ranking_check.h"

namespace {

using namespace textile;
using nlohmann::json;

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  return json::parse(in);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"textile-eval-check: the figures of a textile-eval report against what "
               "textile-query returns for the same settings"};
  app.require_subcommand(1);
  std::string results, set, table, gallery, queries, rankings, summary;
  bool all = false, exclude_self = false;
  double tolerance = 1e-9;
  CLI::App* plan = app.add_subcommand("plan", "the rankings of a set to replay: TABLE<TAB>ARGS");
  CLI::App* tables = app.add_subcommand("tables", "the tables a server needs for them");
  for (CLI::App* sub : {plan, tables}) {
    sub->add_option("--results", results, "results.json of textile-eval")->required();
    sub->add_option("--set", set, "the set's name in results.json")->required();
    sub->add_flag("--all", all, "every ranking of the set (default: the default fused ranking "
                                "and the best single table)");
  }
  CLI::App* score = app.add_subcommand("score", "score textile-query --json lines");
  score->add_option("--gallery", gallery, "the manifest the store was indexed from")->required();
  score->add_option("--queries", queries, "the manifest textile-query --list sent")->required();
  score->add_option("--rankings", rankings, "textile-query --json output")->required();
  score->add_flag("--exclude-self", exclude_self, "the queries were sent with --exclude-self");
  auto* results_option = score->add_option("--results", results, "results.json to compare with");
  score->add_option("--set", set, "the set's name in results.json")->needs(results_option);
  score->add_option("--table", table, "the row's table in results.json")->needs(results_option);
  score->add_option("--tolerance", tolerance, "largest difference taken as equal")
      ->capture_default_str();
  score->add_option("--summary", summary,
                    "append SET TABLE P@1 mAP REPORT_P@1 REPORT_mAP equal|DIFFERENT (tab separated)")
      ->needs(results_option);
  CLI11_PARSE(app, argc, argv);

  try {
    if (plan->parsed() || tables->parsed()) {
      const std::vector<eval::ReplayRow> rows = eval::ReplayRows(ReadJson(results), set, all);
      if (tables->parsed()) {
        std::string list;
        for (const std::string& t : eval::ReplayTables(rows)) list += (list.empty() ? "" : ",") + t;
        std::cout << list << "\n";
        return 0;
      }
      for (const eval::ReplayRow& r : rows) {
        std::cout << r.table << "\t";
        for (size_t i = 0; i < r.query_args.size(); ++i) std::cout << (i ? " " : "") << r.query_args[i];
        std::cout << "\n";
      }
      return 0;
    }
    if (!results.empty() && (set.empty() || table.empty()))
      throw std::invalid_argument("--results needs --set and --table");
    std::ifstream in(rankings);
    if (!in) throw std::runtime_error(rankings + ": cannot read");
    const query::RetrievalScores s = eval::ScoreJsonRankings(
        eval::ReadLabelledManifest(gallery), eval::ReadLabelledManifest(queries), in, exclude_self);
    std::printf("textile-query: %d queries, P@1 %.6f mAP %.6f\n", s.queries, s.p_at_1, s.map);
    if (results.empty()) return 0;
    std::optional<json> row;
    for (const eval::ReplayRow& r : eval::ReplayRows(ReadJson(results), set, true))
      if (r.table == table) row = r.row;
    if (!row) throw std::runtime_error(results + ": set '" + set + "' has no row '" + table + "'");
    const double p = (*row)["p_at_1"], map = (*row)["map"];
    const double dp = s.p_at_1 - p, dmap = s.map - map;
    const bool equal = std::abs(dp) <= tolerance && std::abs(dmap) <= tolerance;
    std::printf("report:       P@1 %.6f mAP %.6f\ndifference:   P@1 %+.2e mAP %+.2e (tolerance %g): %s\n",
                p, map, dp, dmap, tolerance, equal ? "equal" : "DIFFERENT");
    if (!summary.empty()) {
      std::ofstream out(summary, std::ios::app);
      char line[160];
      std::snprintf(line, sizeof line, "\t%.6f\t%.6f\t%.6f\t%.6f\t%s\n", s.p_at_1, s.map, p, map,
                    equal ? "equal" : "DIFFERENT");
      out << set << "\t" << table << line;
      if (!out) throw std::runtime_error(summary + ": cannot write");
    }
    return equal ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "textile-eval-check: " << e.what() << "\n";
    return 2;
  }
}
