#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace textile {

// Charts for the PNG figures people read (light study, evaluation report), drawn by gnuplot's
// pngcairo terminal (Debian gnuplot-nox). WriteChart writes a self-contained script (the data
// inline, so the figure is reproducible from the .gp file alone) beside the PNG and runs
// gnuplot on it.
enum class SeriesStyle { kLinesPoints, kLines, kPoints };

struct ChartSeries {
  std::string name{};  // the legend entry; empty: not in the legend
  std::vector<double> x{}, y{};  // NaN y: a missing point (the line breaks there)
  SeriesStyle style = SeriesStyle::kLinesPoints;
  int colour = -1;  // palette index (ChartColour); -1: the series' position
  bool dashed = false;
  double width = 1.5;  // line width (pt)
  int point_type = -1;  // gnuplot point type; -1: by position
  // Text beside each point (empty entries: none); when set, as long as x.
  std::vector<std::string> labels{};
  bool right_axis = false;  // plotted against the right-hand y axis (Chart::y2_label)
};

// A vertical line across the plot at x (e.g. a breaking point), labelled at its top; with
// `horizontal`, a line across the plot at y = x on the left axis (e.g. a quality threshold).
struct ChartMarker {
  double x = 0;
  std::string label{};
  int colour = -1;  // -1: black
  bool horizontal = false;
};

struct Chart {
  std::string title{}, x_label{}, y_label{};  // axis labels carry their units: "noise sigma (%)"
  bool log_x = false, log_y = false;
  std::string y2_label{};  // the right-hand axis of right_axis series (empty: none)
  std::optional<std::pair<double, double>> x_range{}, y_range{};  // unset: gnuplot's autoscale
  std::vector<ChartSeries> series{};
  std::vector<ChartMarker> markers{};
  // gnuplot "set key" arguments: "top right", "bottom left", "outside right top", ...
  std::string key = "outside right top";
  int width = 960, height = 600;  // pixels
};

// Writes `png` and its script (`png` with the extension .gp) and runs gnuplot (the program in
// $TEXTILE_GNUPLOT, else `gnuplot` on the PATH). Throws std::runtime_error naming the chart and
// gnuplot's message when the script fails or gnuplot is missing, std::invalid_argument on a
// series whose x, y (and labels) differ in length.
void WriteChart(const Chart& chart, const std::filesystem::path& png);

// The script WriteChart runs (for tests and for people who want to restyle a figure).
std::string ChartScript(const Chart& chart, const std::filesystem::path& png);

// A qualitative palette (Tableau 10) as "#rrggbb", index modulo 10.
std::string ChartColour(int index);

}  // namespace textile
