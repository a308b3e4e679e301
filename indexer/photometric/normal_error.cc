#include "indexer/photometric/normal_error.h"

#include <algorithm>
#include <cmath>

namespace textile::photometric {

double MeanAngularErrorDeg(const cv::Mat& normal, const cv::Mat& reference, const cv::Mat& mask) {
  CV_Assert(normal.size() == reference.size() && normal.type() == CV_32FC3 &&
            reference.type() == CV_32FC3);
  double sum = 0;
  long count = 0;
  for (int y = 0; y < normal.rows; ++y)
    for (int x = 0; x < normal.cols; ++x) {
      if (!mask.empty() && !mask.at<uchar>(y, x)) continue;
      const cv::Vec3f a = normal.at<cv::Vec3f>(y, x), b = reference.at<cv::Vec3f>(y, x);
      const double na = cv::norm(a), nb = cv::norm(b);
      if (na == 0 || nb == 0) {
        sum += 90.0;  // an unsolved pixel counts as a right-angle error
      } else {
        sum += std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0)) * 180.0 / M_PI;
      }
      ++count;
    }
  return count ? sum / count : 0.0;
}

}  // namespace textile::photometric
