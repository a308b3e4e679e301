#include "indexer/core/line_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace textile {
namespace {

// "Nice" tick step (1, 2 or 5 times a power of ten) for about `count` ticks over `span`.
double TickStep(double span, int count) {
  const double raw = span / std::max(count, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * magnitude) return m * magnitude;
  return 10 * magnitude;
}

std::string Format(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buffer;
}

}  // namespace

cv::Scalar ChartColour(int index) {
  static const cv::Scalar kPalette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                                        {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127},
                                        {34, 189, 188}, {207, 190, 23}};
  return kPalette[((index % 10) + 10) % 10];
}

cv::Mat DrawLineChart(const std::vector<ChartSeries>& series, const ChartOptions& options) {
  cv::Mat image(options.size, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = 190, top = 50, bottom = 55;
  const cv::Rect plot(left, top, options.size.width - left - right, options.size.height - top - bottom);
  auto tx = [&](double x) { return options.log_x ? std::log10(std::max(x, 1e-300)) : x; };

  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const ChartSeries& s : series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, tx(s.x[i]));
      x1 = std::max(x1, tx(s.x[i]));
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 - x0 < 1e-12) x1 = x0 + 1;
  y0 = std::min(y0, 0.0);
  if (y1 - y0 < 1e-12) y1 = y0 + 1;
  y1 += 0.05 * (y1 - y0);
  auto px = [&](double x) { return plot.x + (tx(x) - x0) / (x1 - x0) * plot.width; };
  auto py = [&](double y) { return plot.y + plot.height - (y - y0) / (y1 - y0) * plot.height; };

  const cv::Scalar grid(225, 225, 225), ink(40, 40, 40);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  // y grid and labels
  const double ystep = TickStep(y1 - y0, 6);
  for (double y = std::ceil(y0 / ystep) * ystep; y <= y1 + 1e-9; y += ystep) {
    const int v = static_cast<int>(py(y));
    cv::line(image, {plot.x, v}, {plot.x + plot.width, v}, grid, 1);
    cv::putText(image, Format(y), {8, v + 4}, font, 0.4, ink, 1, cv::LINE_AA);
  }
  // x grid and labels: decades (and 2, 5) on log axes
  std::vector<double> xticks;
  if (options.log_x) {
    for (int e = static_cast<int>(std::floor(x0)); e <= static_cast<int>(std::ceil(x1)); ++e)
      for (double m : {1.0, 2.0, 5.0}) {
        const double t = std::log10(m) + e;
        if (t >= x0 - 1e-9 && t <= x1 + 1e-9) xticks.push_back(std::pow(10.0, t));
      }
  } else {
    const double xstep = TickStep(x1 - x0, 8);
    for (double x = std::ceil(x0 / xstep) * xstep; x <= x1 + 1e-9; x += xstep) xticks.push_back(x);
  }
  for (double x : xticks) {
    const int u = static_cast<int>(px(x));
    cv::line(image, {u, plot.y}, {u, plot.y + plot.height}, grid, 1);
    cv::putText(image, Format(x), {u - 10, plot.y + plot.height + 18}, font, 0.4, ink, 1, cv::LINE_AA);
  }
  cv::rectangle(image, plot, ink, 1);

  for (size_t k = 0; k < series.size(); ++k) {
    const ChartSeries& s = series[k];
    std::vector<cv::Point> points;
    for (size_t i = 0; i < s.x.size(); ++i)
      if (std::isfinite(s.y[i]))
        points.emplace_back(static_cast<int>(px(s.x[i])), static_cast<int>(py(s.y[i])));
    if (points.size() > 1) cv::polylines(image, points, false, s.colour, 2, cv::LINE_AA);
    for (const cv::Point& p : points) cv::circle(image, p, 3, s.colour, cv::FILLED, cv::LINE_AA);
    const int ly = plot.y + 12 + static_cast<int>(k) * 18;
    cv::line(image, {plot.x + plot.width + 12, ly - 4}, {plot.x + plot.width + 32, ly - 4}, s.colour, 2);
    cv::putText(image, s.name, {plot.x + plot.width + 38, ly}, font, 0.4, ink, 1, cv::LINE_AA);
  }
  cv::putText(image, options.title, {left, 20}, font, 0.55, ink, 1, cv::LINE_AA);
  cv::putText(image, options.x_label, {plot.x + plot.width / 2 - 60, options.size.height - 12}, font, 0.45,
              ink, 1, cv::LINE_AA);
  cv::putText(image, options.y_label, {8, top - 8}, font, 0.45, ink, 1, cv::LINE_AA);
  return image;
}

}  // namespace textile
