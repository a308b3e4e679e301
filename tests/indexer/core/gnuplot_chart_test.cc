#include "indexer/core/gnuplot_chart.h"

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
