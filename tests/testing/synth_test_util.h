#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

namespace textile::testing {

// Angle (deg) between a ground-truth normal and the one from central differences of the height
// map at every interior pixel (q = dh/dy with y up = (h[r-1] - h[r+1]) / 2).
inline std::vector<double> NormalVsHeightErrors(const cv::Mat& height, const cv::Mat& normal) {
  std::vector<double> errors;
  for (int r = 1; r + 1 < height.rows; ++r)
    for (int c = 1; c + 1 < height.cols; ++c) {
      const double p = 0.5 * (height.at<float>(r, c + 1) - height.at<float>(r, c - 1));
      const double q = 0.5 * (height.at<float>(r - 1, c) - height.at<float>(r + 1, c));
      cv::Vec3d fd(-p, -q, 1);
      fd /= cv::norm(fd);
      const cv::Vec3d n(normal.at<cv::Vec3f>(r, c));
      errors.push_back(std::acos(std::clamp(fd.dot(n) / cv::norm(n), -1.0, 1.0)) * 180 / CV_PI);
    }
  return errors;
}

// |central difference of h - Simpson average of the stored gradient| over the same two pixels:
// (h[c+1] - h[c-1]) / 2 = mean of p over [c-1, c+1] ~ (p[c-1] + 4 p[c] + p[c+1]) / 6, and the
// same for q along rows (y up). Small residuals mean p, q are the derivative of height_gt,
// independently of how finely the yarns are resolved.
inline std::vector<double> GradientResiduals(const cv::Mat& h, const cv::Mat& p, const cv::Mat& q) {
  std::vector<double> out;
  for (int r = 1; r + 1 < h.rows; ++r)
    for (int c = 1; c + 1 < h.cols; ++c) {
      const double fd_p = 0.5 * (h.at<float>(r, c + 1) - h.at<float>(r, c - 1));
      const double fd_q = 0.5 * (h.at<float>(r - 1, c) - h.at<float>(r + 1, c));
      const double s_p =
          (p.at<float>(r, c - 1) + 4 * p.at<float>(r, c) + p.at<float>(r, c + 1)) / 6;
      const double s_q =
          (q.at<float>(r - 1, c) + 4 * q.at<float>(r, c) + q.at<float>(r + 1, c)) / 6;
      out.push_back(std::abs(fd_p - s_p));
      out.push_back(std::abs(fd_q - s_q));
    }
  return out;
}

inline double Percentile(std::vector<double> v, double fraction) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(fraction * (v.size() - 1))];
}

}  // namespace textile::testing
