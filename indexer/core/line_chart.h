#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace textile {

// A small line chart drawn with OpenCV, for the PNG figures people look at (speed against
// accuracy, precision-recall): several named series on shared axes, optional log-scale x.
struct ChartSeries {
  std::string name;
  std::vector<double> x, y;
  cv::Scalar colour;  // BGR
};

struct ChartOptions {
  std::string title, x_label, y_label;
  bool log_x = false;
  cv::Size size = {720, 480};
};

// Returns a CV_8UC3 BGR image ready for cv::imwrite.
cv::Mat DrawLineChart(const std::vector<ChartSeries>& series, const ChartOptions& options);

// A qualitative palette (Tableau 10), index modulo 10.
cv::Scalar ChartColour(int index);

}  // namespace textile
