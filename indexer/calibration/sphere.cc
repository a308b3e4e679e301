#include "indexer/calibration/sphere.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "indexer/calibration/calibration_capture.h"

namespace textile::calibration {
namespace {

// The largest 8-connected region of a binary mask (CV_8UC1 255 inside); empty when none.
cv::Mat LargestRegion(const cv::Mat& mask) {
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask != 0, labels, stats, centroids, 8);
  int best = 0, best_area = 0;
  for (int k = 1; k < count; ++k)
    if (stats.at<int>(k, cv::CC_STAT_AREA) > best_area)
      best = k, best_area = stats.at<int>(k, cv::CC_STAT_AREA);
  return best == 0 ? cv::Mat() : cv::Mat(labels == best);
}

}  // namespace

Circle FitSphereCircle(const cv::Mat& mask, const std::string& what) {
  const cv::Mat region = LargestRegion(mask);
  if (region.empty()) throw CalibrationError(what + ": the sphere's mask is empty");
  const int last_row = region.rows - 1, last_col = region.cols - 1;
  if (cv::countNonZero(region.row(0)) || cv::countNonZero(region.row(last_row)) ||
      cv::countNonZero(region.col(0)) || cv::countNonZero(region.col(last_col)))
    throw CalibrationError(what + ": the sphere is cut by the frame (its mask touches the image "
                           "border); move the sphere or the camera so that all of it is seen");
  const cv::Moments m = cv::moments(region, true);
  Circle circle;
  circle.cx = m.m10 / m.m00;
  circle.cy = m.m01 / m.m00;
  circle.radius = std::sqrt(m.m00 / CV_PI);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(region, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  double sum = 0, sum_sq = 0;
  size_t points = 0;
  for (const auto& contour : contours)
    for (const cv::Point& p : contour) {
      const double d = std::hypot(p.x - circle.cx, p.y - circle.cy);
      sum += d, sum_sq += d * d, ++points;
    }
  const double mean = sum / std::max<size_t>(points, 1);
  circle.residual_px = std::sqrt(std::max(0.0, sum_sq / std::max<size_t>(points, 1) - mean * mean));
  const double limit = std::max(1.5, 0.03 * circle.radius);
  if (circle.residual_px > limit) {
    char cause[160];
    std::snprintf(cause, sizeof cause,
                  ": the sphere's outline is no circle (RMS %.2f px from one, limit %.2f px)",
                  circle.residual_px, limit);
    throw CalibrationError(what + cause);
  }
  return circle;
}

cv::Mat FindSphereMask(const std::vector<cv::Mat>& images, SphereSurface surface) {
  std::vector<cv::Mat> grey(images.size());
  for (size_t i = 0; i < images.size(); ++i) cv::cvtColor(images[i], grey[i], cv::COLOR_RGB2GRAY);
  cv::Mat summary(grey.front().size(), CV_32FC1);
  std::vector<float> values(grey.size());
  for (int y = 0; y < summary.rows; ++y)
    for (int x = 0; x < summary.cols; ++x) {
      for (size_t i = 0; i < grey.size(); ++i) values[i] = grey[i].at<float>(y, x);
      const auto pick = surface == SphereSurface::kMirror ? values.begin() + values.size() / 2
                                                          : values.end() - 1;
      std::nth_element(values.begin(), pick, values.end());
      summary.at<float>(y, x) = *pick;
    }
  double hi = 0;
  cv::minMaxLoc(summary, nullptr, &hi);
  cv::Mat bytes, binary;
  summary.convertTo(bytes, CV_8U, hi > 0 ? 255.0 / hi : 0.0);
  // Otsu splits sphere from background; the threshold then goes a quarter of the way from the
  // background's mean to the sphere's, so that a sphere's dim side (lit by few lights) stays in.
  const double otsu = cv::threshold(bytes, binary, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  const double below = cv::mean(bytes, binary == 0)[0], above = cv::mean(bytes, binary)[0];
  cv::threshold(bytes, binary, std::min(otsu, below + 0.25 * (above - below)), 255,
                cv::THRESH_BINARY);
  cv::morphologyEx(binary, binary, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(binary, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::Mat mask = cv::Mat::zeros(binary.size(), CV_8UC1);
  if (contours.empty()) return mask;
  const auto largest = std::max_element(contours.begin(), contours.end(), [](auto& a, auto& b) {
    return cv::contourArea(a) < cv::contourArea(b);
  });
  cv::drawContours(mask, contours, static_cast<int>(largest - contours.begin()), 255, cv::FILLED);
  return mask;
}

cv::Vec3d SphereNormal(const Circle& circle, double x, double y) {
  const double nx = (x - circle.cx) / circle.radius, ny = -(y - circle.cy) / circle.radius;
  const double zz = 1 - nx * nx - ny * ny;
  return cv::Vec3d(nx, ny, zz > 0 ? std::sqrt(zz) : 0.0);
}

}  // namespace textile::calibration
