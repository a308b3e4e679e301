// The report's charts as a reader sees them: breaking points on their curves with their values
// in the key (no text on the plot that a line could strike through), the reference named where
// it cannot collide with the axis, perfect curves inside the axes.
#include "query/eval/report_charts.h"

#include <cmath>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "tests/testing/temp_dir.h"

namespace textile::eval {
namespace {

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

Sweep BlurSweep(int reference) {
  Sweep s;
  s.id = "retrieval_blur";
  s.title = "Retrieval: mAP against blur";
  s.x_label = "Gaussian blur sigma (px)";
  s.y_label = "mAP";
  s.x = {0, 1, 2, 4};
  s.reference = reference;
  s.rule = kMapFallsByATenth;
  s.search_above = true;
  for (const auto& [name, y] :
       {std::pair<std::string, std::vector<double>>{"mr8/albedo", {1, 0.95, 0.8, 0.5}},
        {"ring/albedo", {1, 1, 1, 1}},
        {"fused", {1, 1, 1, 1}}}) {
    s.curves.emplace_back();
    s.curves.back().name = name;
    s.curves.back().y = y;
  }
  s.FindBreaks();
  return s;
}

TEST(ReportCharts, SweepMarksBreaksOnTheCurveAndNamesThemInTheKey) {
  testing::TempDir dir("report_charts_sweep");
  const Sweep sweep = BlurSweep(0);
  ASSERT_TRUE(sweep.curves[0].above);
  EXPECT_NEAR(sweep.curves[0].above->x, 4.0 / 3, 1e-9);  // 0.9 between 0.95 (1 px) and 0.8 (2 px)
  WriteSweep(sweep, dir.path());
  ASSERT_TRUE(std::filesystem::file_size(dir / "retrieval_blur.png") > 0);
  const std::string script = ReadText(dir / "retrieval_blur.gp");
  // The value in the curve's key entry, with the axis's unit; the curve hidden under the fused
  // one says so.
  EXPECT_NE(script.find("title \"mr8/albedo (breaks > 1.33 px)\""), std::string::npos) << script;
  EXPECT_NE(script.find("title \"ring/albedo (same as fused)\""), std::string::npos);
  EXPECT_NE(script.find("title \"fused (default)\""), std::string::npos);
  // An open circle (pt 6) at the break, on the curve: mAP 0.9 at 1.33 px.
  const std::regex circle(R"(\$d\d+ << EOD\n1\.3333333\d* 0\.9\d*\nEOD)");
  EXPECT_TRUE(std::regex_search(script, circle)) << script;
  EXPECT_NE(script.find("pt 6 ps 2.6 notitle"), std::string::npos);
  // No text placed on the plot, the reference (the first setting) in the x label, not as a
  // line on the axis.
  EXPECT_EQ(script.find("set label"), std::string::npos);
  EXPECT_EQ(script.find("set arrow"), std::string::npos);
  EXPECT_NE(script.find("set xlabel \"Gaussian blur sigma (px); reference 0 px\""),
            std::string::npos);
}

TEST(ReportCharts, InnerReferenceIsOneLineNamedInTheKey) {
  testing::TempDir dir("report_charts_reference");
  WriteSweep(BlurSweep(1), dir.path());
  const std::string script = ReadText(dir / "retrieval_blur.gp");
  EXPECT_NE(script.find("set arrow from 1, graph 0 to 1, graph 1"), std::string::npos);
  EXPECT_NE(script.find("title \"reference 1 px\""), std::string::npos);
  EXPECT_NE(script.find("set xlabel \"Gaussian blur sigma (px)\""), std::string::npos);
}

TEST(ReportCharts, PerfectCurvesLieInsideTheAxesAndCoincidingOnesNest) {
  testing::TempDir dir("report_charts_curves");
  SetEvaluation e;
  e.set = "thesis";
  // Precision 1 up to recall 1 (on the top border of [0, 1]), fallout 0 (on the left border).
  const std::vector<query::CurvePoint> perfect = {
      {.cutoff = 1, .precision = 1, .recall = 0.5},
      {.cutoff = 2, .precision = 1, .recall = 1},
      {.cutoff = 4, .precision = 0.5, .recall = 1, .fallout = 0.5}};
  for (const char* table : {"combined/albedo", "histogram/albedo"})
    e.rows.push_back({.set = "thesis",
                      .method = "x",
                      .data = "albedo",
                      .table = table,
                      .map = 1,
                      .curve = perfect});
  e.rows.push_back({.set = "thesis",
                    .method = "mr4",
                    .data = "albedo",
                    .table = "mr4/albedo",
                    .map = 0.5,
                    .curve = {{.cutoff = 1, .precision = 0.5, .recall = 0.2, .fallout = 0.1},
                              {.cutoff = 4, .precision = 0.3, .recall = 1, .fallout = 0.9}}});
  WriteCurveCharts(e, {0, 1, 2}, dir.path());
  for (const char* chart : {"curves_thesis_rp.gp", "curves_thesis_roc.gp"}) {
    const std::string script = ReadText(dir / chart);
    EXPECT_NE(script.find("set yrange [0:1.02]"), std::string::npos) << chart;
    // The first of two coinciding curves 3 px wider, so both show.
    EXPECT_NE(script.find("lw 4.5 title \"combined/albedo, mAP 1\""), std::string::npos) << script;
    EXPECT_NE(script.find("lw 1.5 title \"histogram/albedo, mAP 1\""), std::string::npos);
    EXPECT_NE(script.find("coinciding curves: nested bands"), std::string::npos);
  }
  EXPECT_NE(ReadText(dir / "curves_thesis_roc.gp").find("set xrange [-0.02:1.02]"),
            std::string::npos);
}

}  // namespace
}  // namespace textile::eval
