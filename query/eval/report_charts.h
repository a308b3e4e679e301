#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "query/eval/curve_analysis.h"
#include "query/eval/retrieval_study.h"

namespace textile::eval {

// The figures of textile-eval's report (docs/evaluation.md): each chart is a PNG drawn by
// gnuplot (indexer/core/gnuplot_chart.h) with its numbers beside it as CSV; the functions return
// the file names they wrote (relative to `dir`) for the report's Markdown.

// A stability sweep: every curve against the swept parameter, each curve's breaking points
// marked as large open circles on the curve with their values in its key entry ("mr8/albedo
// (breaks > 1.07 px)"), the reference a thin line named in the key (in the x label where it is
// the first or last setting); writes ID.png and ID.csv (every curve). `max_curves` > 0 draws only
// that many curves: those with the best mean value over the sweep by the sweep's rule (the fused
// curve always), so the chart stays readable; the CSV keeps all.
std::vector<std::string> WriteSweep(const Sweep& sweep, const std::filesystem::path& dir,
                                    int max_curves = 0);

// The cost of a ranking used on a speed-against-accuracy chart.
enum class Cost { kExtractMs, kQueryMs, kVectorBytes };
std::string ToString(Cost cost);  // "extract_ms", "query_ms", "vector_bytes"
double CostOf(const RankingRow& row, Cost cost);

// mAP against one cost for every ranking of a set (stored tables by data type, fused rankings),
// the Pareto front (cheaper and better) drawn as a line through its points, numbered on the
// chart and named in the key; writes speed_SET_COST.png. Returns the Pareto front's row indices
// too.
std::string WriteSpeedAccuracyChart(const SetEvaluation& evaluation, Cost cost,
                                    const std::filesystem::path& dir, std::vector<int>* front);

// Recall-precision and ROC curves of the given rows of a set (rows with curves), the axes a
// little beyond [0, 1] so perfect curves show, coinciding curves as nested bands (wider under
// narrower); writes curves_SET_rp.png and curves_SET_roc.png.
std::vector<std::string> WriteCurveCharts(const SetEvaluation& evaluation,
                                          const std::vector<int>& rows,
                                          const std::filesystem::path& dir);

// One results.json "retrieval" row ({"set", "method", "data", "p_at_1", "map", "extract_ms",
// "query_ms", "vector_bytes"} and "table").
nlohmann::json RowJson(const RankingRow& row);

// The sweep's numbers as JSON (x, every curve's y and breaking points).
nlohmann::json SweepJson(const Sweep& sweep);

// A breaking point in words for the report's tables: "4.1", "refused at 0", "> 5 (holds)".
std::string DescribeBreak(const std::optional<BreakingPoint>& point, const Sweep& sweep,
                          bool above);

}  // namespace textile::eval
