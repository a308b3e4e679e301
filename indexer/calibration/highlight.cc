#include "indexer/calibration/highlight.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "indexer/photometric/photometric_stereo.h"

namespace textile::calibration {
namespace {

std::string Format(const char* format, double a, double b = 0, double c = 0, double d = 0,
                   double e = 0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, format, a, b, c, d, e);
  return buffer;
}

}  // namespace

Highlight FindHighlight(const cv::Mat& image, const Circle& sphere,
                        const HighlightOptions& options) {
  Highlight h;
  cv::Mat luma;
  cv::cvtColor(image, luma, cv::COLOR_RGB2GRAY);
  cv::Mat inside = cv::Mat::zeros(image.size(), CV_8UC1);
  cv::circle(inside, cv::Point(cvRound(sphere.cx), cvRound(sphere.cy)),
             std::max(1, cvRound(options.rim * sphere.radius)), 255, cv::FILLED);
  std::vector<float> values;
  values.reserve(cv::countNonZero(inside));
  for (int y = 0; y < luma.rows; ++y)
    for (int x = 0; x < luma.cols; ++x)
      if (inside.at<uchar>(y, x)) values.push_back(luma.at<float>(y, x));
  if (values.empty()) {
    h.refused = "the sphere covers no pixel";
    return h;
  }
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  h.median = values[values.size() / 2];
  cv::minMaxLoc(luma, nullptr, &h.peak, nullptr, nullptr, inside);
  if (h.peak < options.min_peak || h.peak < options.min_contrast * h.median) {
    h.refused = Format("no highlight: the brightest sphere pixel (%.3f of full scale) is not "
                       "%.0f times the sphere's median (%.3f)",
                       h.peak, options.min_contrast, h.median);
    return h;
  }
  const float level = static_cast<float>(options.blob_level * h.peak);
  cv::Mat blobs = (luma > level) & inside, labels;
  const int count = cv::connectedComponents(blobs, labels, 8, CV_32S);
  // Per blob: weight, weighted first and second moments, area, saturated pixels.
  struct Blob { double w = 0, wx = 0, wy = 0, wxx = 0; int area = 0, saturated = 0; };
  std::vector<Blob> blob(count);
  for (int y = 0; y < luma.rows; ++y)
    for (int x = 0; x < luma.cols; ++x) {
      const int k = labels.at<int>(y, x);
      if (k == 0) continue;
      const double w = luma.at<float>(y, x) - level;
      Blob& b = blob[k];
      b.w += w, b.wx += w * x, b.wy += w * y, b.wxx += w * (double(x) * x + double(y) * y);
      ++b.area;
      const cv::Vec3f v = image.at<cv::Vec3f>(y, x);
      b.saturated += std::max({v[0], v[1], v[2]}) >= photometric::kSaturation;
    }
  std::vector<int> order;
  for (int k = 1; k < count; ++k) order.push_back(k);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return blob[a].w > blob[b].w; });
  const Blob& main = blob[order.front()];
  h.x = main.wx / main.w;
  h.y = main.wy / main.w;
  h.pixels = main.area;
  h.saturated_pixels = main.saturated;
  h.spread_px = std::sqrt(std::max(0.0, main.wxx / main.w - h.x * h.x - h.y * h.y));
  if (order.size() > 1 && blob[order[1]].w >= options.second_blob_fraction * main.w) {
    const Blob& other = blob[order[1]];
    h.refused = Format("two highlights: at (%.1f, %.1f) and (%.1f, %.1f), the second with %.0f %% "
                       "of the first's weight (another light on, or a reflection in the room)",
                       h.x, h.y, other.wx / other.w, other.wy / other.w, 100 * other.w / main.w);
    return h;
  }
  const double limit = options.max_blob_fraction * CV_PI * sphere.radius * sphere.radius;
  if (h.pixels > limit)
    h.refused = Format("saturated blob too large: %.0f px (%.0f saturated) above %.0f %% of the "
                       "peak, over the limit of %.0f px (%.1f %% of the sphere): overexposed, or "
                       "the light too near or too wide",
                       h.pixels, h.saturated_pixels, 100 * options.blob_level, limit,
                       100 * options.max_blob_fraction);
  return h;
}

cv::Vec3d MirrorLightDirection(const cv::Vec3d& normal) {
  const cv::Vec3d v(0, 0, 1);
  return 2 * normal.dot(v) * normal - v;
}

}  // namespace textile::calibration
