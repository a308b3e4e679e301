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

// The unit of an axis label "name (unit...)" when it is a short one ("px", "deg", "%", "+-%",
// "x"), to write a value with it: "1.07 px", "0.8x"; empty when the label names none.
std::string UnitOf(const std::string& label) {
  const size_t open = label.rfind('(');
  if (open == std::string::npos) return "";
  const std::string inside = label.substr(open + 1);
  const std::string unit = inside.substr(0, inside.find_first_of(" ;,)"));
  if (unit == "+-%") return "%";
  for (const char* known : {"px", "deg", "%", "x", "ms"})
    if (unit == known) return unit;
  return "";
}

std::string WithUnit(double v, const std::string& unit) {
  if (unit.empty()) return Format(v);
  return Format(v) + (unit == "x" ? "" : " ") + unit;
}

// Curves a reader cannot tell apart on the chart: within `tolerance` everywhere (NaN where the
// other is NaN).
bool SameValues(const std::vector<double>& a, const std::vector<double>& b, double tolerance) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k) {
    if (std::isfinite(a[k]) != std::isfinite(b[k])) return false;
    if (std::isfinite(a[k]) && std::abs(a[k] - b[k]) > tolerance) return false;
  }
  return true;
}

// The curve's value at x, interpolated between its neighbouring settings along the segment the
// chart draws (straight in log x on a log axis), so a marker there sits on the line.
double OnCurve(const std::vector<double>& xs, const std::vector<double>& ys, double x, bool log_x) {
  for (size_t k = 0; k + 1 < xs.size(); ++k) {
    if (x < xs[k] || x > xs[k + 1]) continue;
    const auto at = [log_x](double v) { return log_x ? std::log(v) : v; };
    const double span = at(xs[k + 1]) - at(xs[k]);
    const double t = span > 0 ? (at(x) - at(xs[k])) / span : 0;
    return ys[k] + t * (ys[k + 1] - ys[k]);
  }
  return NAN;
}

// A fused ranking's name: "default fusion (albedo)", "default's first 2", "greedy, 3 tables".
std::string FusedLabel(const RankingRow& row) {
  const std::string tables =
      std::to_string(std::count(row.table.begin(), row.table.end(), ',') + 1);
  if (row.data == "greedy") return "greedy, " + tables + " tables";
  if (row.data == "default-prefix") return "default's first " + tables;
  return "default fusion (" + row.data + ")";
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
  // The reference: one thin line with a key entry, or named in the x label where it is the first
  // or last setting (a line there would lie on the axis).
  const double reference = sweep.x[sweep.reference];
  const std::string unit = UnitOf(sweep.x_label);
  const bool at_end = sweep.reference == 0 || sweep.reference + 1 == int(sweep.x.size());
  Chart chart{sweep.title,
              sweep.x_label + (at_end ? "; reference " + WithUnit(reference, unit) : ""),
              sweep.y_label, sweep.log_x};
  // mAP on its whole scale; an error from 0, so its growth reads as a ratio.
  double top = 0;
  for (int i : drawn)
    for (double v : sweep.curves[i].y)
      if (std::isfinite(v)) top = std::max(top, v);
  chart.y_range = sweep.rule.higher_is_worse ? std::pair{0.0, top > 0 ? 1.04 * top : 1.0}
                                             : std::pair{0.0, 1.02};
  if (sweep.log_x) chart.x_tics = sweep.x;  // gnuplot would label the decades only
  chart.key = "outside right top";
  chart.width = 1100;
  if (!at_end) chart.markers.push_back({reference, "reference " + WithUnit(reference, unit), -1});
  // Each breaking point as a large open circle on its curve, its value in the curve's key entry.
  std::vector<ChartSeries> breaks;
  int colour = 0;
  // Curves closer than half a percent of the y axis look the same.
  const double same_within = 0.005 * (chart.y_range->second - chart.y_range->first);
  for (size_t d = 0; d < drawn.size(); ++d) {
    const int i = drawn[d];
    const SweepCurve& c = sweep.curves[i];
    const bool fused = c.name == "fused";
    const int curve_colour = fused ? 7 : colour;
    std::vector<std::string> notes;
    ChartSeries circles{.style = SeriesStyle::kPoints, .colour = curve_colour, .width = 2,
                        .point_type = 6, .point_size = 2.6};
    for (const auto& [point, side] : {std::pair{c.below, "<"}, std::pair{c.above, ">"}}) {
      if (!point) continue;
      notes.push_back(std::string(point->refused ? "refused at " : side + std::string(" ")) +
                      WithUnit(point->x, unit));
      if (point->refused) continue;  // no measure there: the curve ends before it
      circles.x.push_back(point->x);
      circles.y.push_back(OnCurve(sweep.x, c.y, point->x, sweep.log_x));
    }
    // "mr8/albedo (breaks < 0.63x, > 1.4x)", "fused (default; breaks > 1.07 px)", and where a
    // curve drawn later hides this one, "ring/albedo (same as fused)".
    std::vector<std::string> parts;
    if (fused) parts.push_back("default");
    std::string breaks_note;
    for (size_t k = 0; k < notes.size(); ++k) breaks_note += (k ? ", " : "breaks ") + notes[k];
    if (!notes.empty()) parts.push_back(breaks_note);
    for (size_t j = drawn.size(); j-- > d + 1;) {
      if (!SameValues(c.y, sweep.curves[drawn[j]].y, same_within)) continue;
      parts.push_back("same as " + sweep.curves[drawn[j]].name);
      break;
    }
    std::string name = c.name;
    for (size_t k = 0; k < parts.size(); ++k) name += (k ? "; " : " (") + parts[k];
    if (!parts.empty()) name += ")";
    chart.series.push_back({.name = name, .x = sweep.x, .y = c.y, .colour = curve_colour,
                            .width = fused ? 3.0 : 1.5});
    if (!circles.x.empty()) breaks.push_back(circles);
    if (!fused && ++colour == 7) ++colour;  // 7 (grey) is the fused curve's
  }
  chart.series.insert(chart.series.end(), breaks.begin(), breaks.end());  // on top of the curves
  if (!breaks.empty())  // a key entry saying what the circles mean
    chart.series.push_back({.name = "breaking point: " + sweep.rule.Describe(),
                            .style = SeriesStyle::kPoints, .colour = 7, .width = 2,
                            .point_type = 6, .point_size = 2.6});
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
    // Distinct shapes for the fused variants, the prefix's larger and open, so points that
    // coincide (the default's first tables and a greedy pick) all stay visible.
    const bool fused = groups[gi].starts_with("fused");
    const bool prefix = groups[gi] == "fused (default-prefix)";
    ChartSeries s{.name = groups[gi], .style = SeriesStyle::kPoints, .colour = int(gi),
                  .point_type = prefix ? 4 : groups[gi] == "fused (greedy)" ? 9 : fused ? 5 : 7,
                  .point_size = prefix ? 2.2 : 1.2};
    for (size_t i = 0; i < e.rows.size(); ++i) {
      const RankingRow& row = e.rows[i];
      const std::string g = row.method == "fused" ? "fused (" + row.data + ")" : row.data;
      if (g != groups[gi] || !std::isfinite(x[i])) continue;
      s.x.push_back(x[i]);
      s.y.push_back(y[i]);
    }
    chart.series.push_back(s);
  }
  // The front's points numbered on the chart, named in the key: names beside close points
  // overlap, numbers up and left of a front point do not (nothing lies there: a point there
  // would dominate it).
  ChartSeries line{.name = "Pareto front", .style = SeriesStyle::kLines, .colour = 7,
                   .dashed = true, .width = 1.5};
  ChartSeries numbers{.style = SeriesStyle::kPoints, .colour = 7, .point_type = 6,
                      .labels_left = true};
  for (int i : front) {
    line.x.push_back(x[i]);
    line.y.push_back(y[i]);
    const RankingRow& row = e.rows[i];
    const std::string name = row.method != "fused" ? row.table : FusedLabel(row);
    const std::string number = std::to_string(line.x.size());
    numbers.labels.push_back(number);
    chart.key_notes.push_back(number + ": " + name + ", mAP " + Format(y[i], 3));
  }
  numbers.x = line.x;
  numbers.y = line.y;
  chart.series.push_back(line);
  chart.series.push_back(numbers);
  // Room above the best points and left of the cheapest for their numbers.
  double lo = INFINITY, hi = -INFINITY, left = INFINITY, right = -INFINITY;
  for (size_t i = 0; i < y.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    lo = std::min(lo, y[i]), hi = std::max(hi, y[i]);
    left = std::min(left, std::log10(x[i])), right = std::max(right, std::log10(x[i]));
  }
  if (lo <= hi) {
    const double span = std::max(hi - lo, 0.05), decades = std::max(right - left, 0.3);
    chart.y_range = std::pair{lo - 0.04 * span, hi + 0.07 * span};
    chart.x_range = std::pair{std::pow(10.0, left - 0.07 * decades),
                              std::pow(10.0, right + 0.03 * decades)};
  }
  const std::string png = "speed_" + e.set + "_" + ToString(cost) + ".png";
  WriteChart(chart, dir / png);
  return png;
}

std::vector<std::string> WriteCurveCharts(const SetEvaluation& e, const std::vector<int>& rows,
                                          const fs::path& dir) {
  Chart rp{e.set + ": recall-precision (every query, pooled by cutoff)", "recall", "precision"};
  Chart roc{e.set + ": ROC (every query, pooled by cutoff)", "fallout (false positive rate)",
            "recall (true positive rate)"};
  // A little beyond [0, 1] so perfect curves (precision 1, a ROC up the recall axis) are not
  // hidden by the border.
  rp.x_range = rp.y_range = roc.y_range = std::pair{0.0, 1.02};
  roc.x_range = std::pair{-0.02, 1.02};
  rp.width = roc.width = 1000;
  // The fused ranking first, so that it lies beneath the curves it coincides with.
  std::vector<int> order = rows;
  std::stable_partition(order.begin(), order.end(),
                        [&](int i) { return e.rows[i].method == "fused"; });
  const auto same_curve = [&](int a, int b) {
    const auto &p = e.rows[a].curve, &q = e.rows[b].curve;
    if (p.size() != q.size()) return false;
    for (size_t k = 0; k < p.size(); ++k)
      if (std::abs(p[k].recall - q[k].recall) > 0.005 ||
          std::abs(p[k].precision - q[k].precision) > 0.005 ||
          std::abs(p[k].fallout - q[k].fallout) > 0.005)
        return false;
    return true;
  };
  bool nested = false;
  for (size_t k = 0; k < order.size(); ++k) {
    const RankingRow& row = e.rows[order[k]];
    const bool fused = row.method == "fused";
    // A curve that later ones coincide with is drawn wider by 3 px per such curve, so each one
    // shows as a band around the next.
    int under = 0;
    for (size_t j = k + 1; j < order.size(); ++j) under += same_curve(order[k], order[j]);
    nested = nested || under > 0;
    ChartSeries a{.name = (fused ? "fused: " + FusedLabel(row) : row.table) + ", mAP " +
                          Format(row.map, 3),
                  .style = SeriesStyle::kLines,
                  .colour = int(std::find(rows.begin(), rows.end(), order[k]) - rows.begin()),
                  .width = std::clamp(1.5 + 3.0 * under, fused ? 3.0 : 1.5, 13.5)};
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
  // Wider first: no band covers a thinner curve drawn before it.
  const auto wider = [](const ChartSeries& a, const ChartSeries& b) { return a.width > b.width; };
  std::stable_sort(rp.series.begin(), rp.series.end(), wider);
  std::stable_sort(roc.series.begin(), roc.series.end(), wider);
  if (nested) rp.key_title = roc.key_title = "coinciding curves: nested bands";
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
