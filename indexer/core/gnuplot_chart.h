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
  // The legend entry; empty: not in the legend. A named series without data is a legend entry
  // only (e.g. saying what a marker drawn by other series means).
  std::string name{};
  std::vector<double> x{}, y{};  // NaN y: a missing point (the line breaks there)
  SeriesStyle style = SeriesStyle::kLinesPoints;
  int colour = -1;  // palette index (ChartColour); -1: the series' position
  bool dashed = false;
  double width = 1.5;  // line width (pt)
  int point_type = -1;  // gnuplot point type; -1: by position
  // Text beside each point (empty entries: none); when set, as long as x.
  std::vector<std::string> labels{};
  bool labels_left = false;  // the text ends left of its point (else it starts right of it)
  double point_size = 1.2;
  bool right_axis = false;  // plotted against the right-hand y axis (Chart::y2_label)
};

// A vertical line across the plot at x (e.g. a reference setting), its label in the key (text
// on the plot would be struck through by the line and collide with its neighbours'); with
// `horizontal`, a line across the plot at y = x on the left axis (e.g. a quality threshold),
// labelled just above the line at the left.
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
  // Unset: the data's range (left-axis series for y) and 3 % more on each side (of the decades on
  // a log axis), so no point lies on the border.
  std::optional<std::pair<double, double>> x_range{}, y_range{};
  // Tic marks at these x values (e.g. a sweep's settings); empty: gnuplot's, and on a log axis
  // spanning less than 2.5 decades 1-2-5 steps (gnuplot would label the decades only).
  std::vector<double> x_tics{};
  std::vector<ChartSeries> series{};
  std::vector<ChartMarker> markers{};
  // gnuplot "set key" arguments: "top right", "bottom left", "outside right top", ...
  std::string key = "outside right top";
  std::string key_title{};  // a line above the key's entries (empty: none)
  std::vector<std::string> key_notes{};  // lines of text below the key's entries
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
