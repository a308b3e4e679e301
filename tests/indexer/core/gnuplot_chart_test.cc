#include "indexer/core/gnuplot_chart.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "tests/testing/temp_dir.h"

namespace textile {
namespace {

Chart Example() {
  Chart chart{"mAP against noise", "noise sigma (% of full scale)", "mAP"};
  chart.series.push_back({.name = "gabor/albedo", .x = {0, 1, 2, 4}, .y = {1, 0.95, 0.8, 0.4}});
  chart.series.push_back({.name = "leung_malik/albedo \"quoted\"",
                          .x = {0, 1, 2, 4},
                          .y = {1, NAN, 0.7, 0.3},
                          .style = SeriesStyle::kPoints,
                          .labels = {"a", "", "c", "d"}});
  chart.markers.push_back({1.6, "breaks at 1.6 %", 0});
  return chart;
}

TEST(GnuplotChart, WritesAPngOfTheRequestedSizeWithItsScript) {
  testing::TempDir dir("gnuplot_chart");
  const Chart chart = Example();
  WriteChart(chart, dir / "chart.png");
  const cv::Mat image = cv::imread((dir / "chart.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, chart.width);
  EXPECT_EQ(image.rows, chart.height);
  // Not a blank canvas: the palette's series colours are drawn.
  std::set<int> colours;
  for (int r = 0; r < image.rows; r += 2)
    for (int c = 0; c < image.cols; c += 2) {
      const cv::Vec3b p = image.at<cv::Vec3b>(r, c);
      colours.insert(p[0] << 16 | p[1] << 8 | p[2]);
    }
  EXPECT_GT(colours.size(), 20u);
  std::ifstream script(dir / "chart.gp");
  const std::string text((std::istreambuf_iterator<char>(script)), {});
  EXPECT_NE(text.find("pngcairo"), std::string::npos);
  EXPECT_NE(text.find("0.95"), std::string::npos);  // the data travel inside the script
  EXPECT_NE(text.find("\\\"quoted\\\""), std::string::npos);
  EXPECT_NE(text.find("set arrow from 1.6"), std::string::npos);
}

// Parses "set <axis>range [lo:hi]" from a script.
std::pair<double, double> RangeOf(const std::string& script, const std::string& axis) {
  const std::string key = "set " + axis + "range [";
  const size_t at = script.find(key);
  EXPECT_NE(at, std::string::npos) << key;
  if (at == std::string::npos) return {NAN, NAN};
  const char* p = script.c_str() + at + key.size();
  char* end = nullptr;
  const double lo = std::strtod(p, &end);
  const double hi = std::strtod(end + 1, nullptr);
  return {lo, hi};
}

TEST(GnuplotChart, RangesFitTheDataWithAMargin) {
  // gnuplot's autoscale would span 0.1-10 on a log axis for data in 0.5-2.
  Chart chart{"scale", "scale (x)", "mAP", true};
  chart.series.push_back({.name = "a", .x = {0.5, 1, 2}, .y = {0.2, 1, NAN}});
  const std::string script = ChartScript(chart, "scale.png");
  const auto [x_lo, x_hi] = RangeOf(script, "x");
  EXPECT_LT(x_lo, 0.5);
  EXPECT_GT(x_lo, 0.45);
  EXPECT_GT(x_hi, 2.0);
  EXPECT_LT(x_hi, 2.2);
  // Linear y: the points stay off the border.
  const auto [y_lo, y_hi] = RangeOf(script, "y");
  EXPECT_NEAR(y_lo, 0.2 - 0.03 * 0.8, 1e-9);
  EXPECT_NEAR(y_hi, 1 + 0.03 * 0.8, 1e-9);
  // A range the caller sets is kept.
  chart.y_range = std::pair{0.0, 1.02};
  EXPECT_EQ(RangeOf(ChartScript(chart, "scale.png"), "y"), std::make_pair(0.0, 1.02));
}

TEST(GnuplotChart, VerticalMarkerLabelsAndNotesGoToTheKey) {
  // Text on the plot at a vertical line is struck through by it and collides with its
  // neighbours': the label is a key entry, and the data-less named series and notes too.
  Chart chart = Example();
  chart.series.push_back({.name = "breaking point", .style = SeriesStyle::kPoints,
                          .point_type = 6, .point_size = 2.6});
  chart.key_notes.push_back("1: gabor/albedo");
  const std::string script = ChartScript(chart, "chart.png");
  EXPECT_EQ(script.find("rotate"), std::string::npos);
  EXPECT_EQ(script.find("set label \"breaks"), std::string::npos);
  EXPECT_NE(
      script.find("keyentry with lines lw 1.2 dt 2 lc rgb \"#1f77b4\" title \"breaks at 1.6 %\""),
      std::string::npos);
  EXPECT_NE(script.find("keyentry with points lc rgb \"#2ca02c\" lw 1.5 pt 6 ps 2.6 title "
                        "\"breaking point\""),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("title \"1: gabor/albedo\""), std::string::npos);
  testing::TempDir dir("gnuplot_chart_key");
  WriteChart(chart, dir / "chart.png");  // gnuplot accepts it
  EXPECT_FALSE(cv::imread((dir / "chart.png").string()).empty());
}

TEST(GnuplotChart, EmptyChartSaysNoData) {
  testing::TempDir dir("gnuplot_chart_empty");
  Chart chart{"nothing", "x", "y"};
  chart.series.push_back({.name = "empty"});
  WriteChart(chart, dir / "empty.png");
  EXPECT_FALSE(cv::imread((dir / "empty.png").string()).empty());
  EXPECT_NE(ChartScript(chart, dir / "empty.png").find("no data"), std::string::npos);
}

TEST(GnuplotChart, RefusesSeriesOfUnequalLengths) {
  Chart chart{"bad", "x", "y"};
  chart.series.push_back({.name = "s", .x = {1, 2}, .y = {1}});
  // Refused before anything is written: the path is never created.
  EXPECT_THROW(WriteChart(chart, "never.png"), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists("never.png"));
}

TEST(GnuplotChart, NamesTheMissingProgram) {
  testing::TempDir dir("gnuplot_chart_missing");
  setenv("TEXTILE_GNUPLOT", "/nonexistent/gnuplot", 1);
  try {
    WriteChart(Example(), dir / "chart.png");
    ADD_FAILURE() << "no error without gnuplot";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot-nox"), std::string::npos) << e.what();
  }
  unsetenv("TEXTILE_GNUPLOT");
}

}  // namespace
}  // namespace textile
