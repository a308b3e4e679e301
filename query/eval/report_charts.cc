#include "query/eval/report_charts.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

#include "indexer/core/gnuplot_chart.h"

namespace textile::eval {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string Format(double v, int digits = 3) {
  if (!std::isfinite(v)) return "NaN";
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

double FiniteMean(const std::vector<double>& y) {
  double sum = 0;
  int n = 0;
  for (double v : y)
    if (std::isfinite(v)) sum += v, ++n;
  return n ? sum / n : NAN;
}

json OptionalBreak(const std::optional<BreakingPoint>& p) {
  if (!p) return nullptr;
  return json{{"x", p->x}, {"refused", p->refused}};
}

}  // namespace

std::string DescribeBreak(const std::optional<BreakingPoint>& point, const Sweep& sweep,
                          bool above) {
  if (!point) {
    const double end = above ? sweep.x.back() : sweep.x.front();
    return std::string(above ? "holds to " : "holds down to ") + Format(end);
  }
  return point->refused ? "refused at " + Format(point->x) : Format(point->x);
}

std::vector<std::string> WriteSweep(const Sweep& sweep, const fs::path& dir, int max_curves) {
  const std::string csv_name = sweep.id + ".csv", png_name = sweep.id + ".png";
  {
    std::ofstream csv(dir / csv_name);
    csv << "x";
    for (const SweepCurve& c : sweep.curves) csv << "," << c.name;
    if (!sweep.aux.empty()) csv << ",aux";
    csv << "\n";
    for (size_t i = 0; i < sweep.x.size(); ++i) {
      csv << sweep.x[i];
      for (const SweepCurve& c : sweep.curves) csv << "," << Format(c.y[i], 6);
      if (!sweep.aux.empty()) csv << "," << Format(sweep.aux[i], 6);
      csv << "\n";
    }
  }
  // The curves drawn: all, or the best by mean over the sweep (and "fused").
  std::vector<int> drawn(sweep.curves.size());
  std::iota(drawn.begin(), drawn.end(), 0);
  if (max_curves > 0 && int(drawn.size()) > max_curves) {
    std::vector<double> score;
    for (const SweepCurve& c : sweep.curves) {
      const double m = FiniteMean(c.y);
      score.push_back(c.name == "fused" ? INFINITY
                      : !std::isfinite(m) ? -INFINITY
                      : sweep.rule.higher_is_worse ? -m
                                                   : m);
    }
    std::stable_sort(drawn.begin(), drawn.end(), [&](int a, int b) { return score[a] > score[b]; });
    drawn.resize(max_curves);
    std::sort(drawn.begin(), drawn.end());
  }
  Chart chart{sweep.title, sweep.x_label, sweep.y_label, sweep.log_x};
  if (!sweep.rule.higher_is_worse) chart.y_range = std::pair{0.0, 1.02};  // mAP
  chart.key = "outside right top";
  chart.width = 1100;
  int colour = 0;
  for (int i : drawn) {
    const SweepCurve& c = sweep.curves[i];
    const bool fused = c.name == "fused";
    ChartSeries s{.name = fused ? "fused (default)" : c.name, .x = sweep.x, .y = c.y,
                  .colour = fused ? 7 : colour, .width = fused ? 3.0 : 1.5};
    chart.series.push_back(s);
    for (const auto& [point, side] : {std::pair{c.below, "<"}, std::pair{c.above, ">"}}) {
      if (!point) continue;
      chart.markers.push_back({point->x,
                               c.name + (point->refused ? " refused " : " breaks ") + side + " " +
                                   Format(point->x),
                               fused ? 7 : colour});
    }
    if (!fused && ++colour == 7) ++colour;  // 7 (grey) is the fused curve's
  }
  // The reference setting, against which breaks are measured.
  chart.markers.push_back({sweep.x[sweep.reference], "reference", -1});
  WriteChart(chart, dir / png_name);
  return {png_name, csv_name};
}

std::string ToString(Cost cost) {
  switch (cost) {
    case Cost::kExtractMs: return "extract_ms";
    case Cost::kQueryMs: return "query_ms";
    case Cost::kVectorBytes: return "vector_bytes";
  }
  return "?";
}

double CostOf(const RankingRow& row, Cost cost) {
  switch (cost) {
    case Cost::kExtractMs: return row.extract_ms > 0 ? row.extract_ms : NAN;
    case Cost::kQueryMs: return row.query_ms > 0 ? row.query_ms : NAN;
    case Cost::kVectorBytes: return row.vector_bytes > 0 ? row.vector_bytes : NAN;
  }
  return NAN;
}

std::string WriteSpeedAccuracyChart(const SetEvaluation& e, Cost cost, const fs::path& dir,
                                    std::vector<int>* front_out) {
  std::vector<double> x, y;
  for (const RankingRow& row : e.rows) {
    x.push_back(CostOf(row, cost));
    y.push_back(row.map);
  }
  const std::vector<int> front = ParetoFront(x, y);
  if (front_out) *front_out = front;
  static const char* kLabels[] = {"extraction CPU time per sample (ms, log scale)",
                                  "query CPU time at the set's gallery size (ms, log scale)",
                                  "stored vector bytes per sample (log scale)"};
  Chart chart{e.set + ": mAP against " + ToString(cost) + " (" + std::to_string(e.rows.size()) +
                  " rankings; line: Pareto front)",
              kLabels[int(cost)], "mAP", true};
  chart.width = 1100;
  chart.height = 650;
  chart.key = "outside right top";
  // One series per data type and one for the fused rankings.
  // Stored tables first, then the fused variants, the defaults last (drawn on top).
  std::vector<std::string> groups;
  for (int pass = 0; pass < 3; ++pass) {
    for (const RankingRow& row : e.rows) {
      const bool fused = row.method == "fused";
      const bool variant = fused && (row.data == "greedy" || row.data == "default-prefix");
      if ((pass == 0) != !fused || (pass == 1) != variant) continue;
      const std::string g = fused ? "fused (" + row.data + ")" : row.data;
      if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
    }
  }
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    ChartSeries s{.name = groups[gi], .style = SeriesStyle::kPoints, .colour = int(gi),
                  .point_type = groups[gi].starts_with("fused") ? 5 : 7};
    for (size_t i = 0; i < e.rows.size(); ++i) {
      const RankingRow& row = e.rows[i];
      const std::string g = row.method == "fused" ? "fused (" + row.data + ")" : row.data;
      if (g != groups[gi] || !std::isfinite(x[i])) continue;
      s.x.push_back(x[i]);
      s.y.push_back(y[i]);
    }
    chart.series.push_back(s);
  }
  ChartSeries line{.name = "Pareto front", .style = SeriesStyle::kLines, .colour = 7,
                   .dashed = true, .width = 1.5};
  for (int i : front) {
    line.x.push_back(x[i]);
    line.y.push_back(y[i]);
    const RankingRow& row = e.rows[i];
    const int tables = int(std::count(row.table.begin(), row.table.end(), ',')) + 1;
    line.labels.push_back(row.method != "fused"   ? row.table
                          : row.data == "greedy"  ? "greedy, " + std::to_string(tables) + " tables"
                          : row.data == "default-prefix"
                              ? "default's first " + std::to_string(tables)
                              : "default fusion");
  }
  // Labels go with a points-only copy so the front's line keeps its legend entry.
  ChartSeries names{.x = line.x, .y = line.y, .style = SeriesStyle::kPoints, .colour = 7,
                    .point_type = 6, .labels = line.labels};
  line.labels.clear();
  chart.series.push_back(line);
  chart.series.push_back(names);
  const std::string png = "speed_" + e.set + "_" + ToString(cost) + ".png";
  WriteChart(chart, dir / png);
  return png;
}

std::vector<std::string> WriteCurveCharts(const SetEvaluation& e, const std::vector<int>& rows,
                                          const fs::path& dir) {
  Chart rp{e.set + ": recall-precision (every query, pooled by cutoff)", "recall", "precision"};
  Chart roc{e.set + ": ROC (every query, pooled by cutoff)", "fallout (false positive rate)",
            "recall (true positive rate)"};
  rp.x_range = rp.y_range = roc.x_range = roc.y_range = std::pair{0.0, 1.0};
  rp.width = roc.width = 1000;
  int colour = 0;
  for (int i : rows) {
    const RankingRow& row = e.rows[i];
    ChartSeries a{.name = row.method == "fused" ? "fused (" + row.data + " default)" : row.table,
                  .style = SeriesStyle::kLines, .colour = colour++,
                  .width = row.method == "fused" ? 3.0 : 1.5};
    ChartSeries b = a;
    for (const query::CurvePoint& p : row.curve) {
      a.x.push_back(p.recall);
      a.y.push_back(p.precision);
      b.x.push_back(p.fallout);
      b.y.push_back(p.recall);
    }
    rp.series.push_back(a);
    roc.series.push_back(b);
  }
  const std::string a = "curves_" + e.set + "_rp.png", b = "curves_" + e.set + "_roc.png";
  WriteChart(rp, dir / a);
  WriteChart(roc, dir / b);
  return {a, b};
}

json RowJson(const RankingRow& row) {
  return {{"set", row.set},
          {"method", row.method},
          {"data", row.data},
          {"table", row.table},
          {"p_at_1", row.p_at_1},
          {"map", row.map},
          {"extract_ms", row.extract_ms},
          {"query_ms", row.query_ms},
          {"vector_bytes", row.vector_bytes}};
}

json SweepJson(const Sweep& sweep) {
  json curves = json::array();
  for (const SweepCurve& c : sweep.curves) {
    json y = json::array();
    for (double v : c.y) y.push_back(std::isfinite(v) ? json(v) : json(nullptr));
    curves.push_back({{"name", c.name},
                      {"y", y},
                      {"break_below", OptionalBreak(c.below)},
                      {"break_above", OptionalBreak(c.above)}});
  }
  json out{{"id", sweep.id},
           {"x_label", sweep.x_label},
           {"y_label", sweep.y_label},
           {"x", sweep.x},
           {"reference_x", sweep.x[sweep.reference]},
           {"rule", sweep.rule.Describe()},
           {"curves", curves}};
  if (!sweep.aux.empty()) out["aux"] = {{"label", sweep.aux_label}, {"values", sweep.aux}};
  return out;
}

}  // namespace textile::eval
