#include "indexer/store/gpu_maps.h"

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace textile::store {
namespace {

float Percentile(const cv::Mat& values, const cv::Mat& mask, double fraction) {
  std::vector<float> inside;
  inside.reserve(values.total());
  for (int y = 0; y < values.rows; ++y)
    for (int x = 0; x < values.cols; ++x)
      if (mask.empty() || mask.at<uchar>(y, x)) inside.push_back(values.at<float>(y, x));
  if (inside.empty()) return 0.f;
  const size_t k = std::min(inside.size() - 1, static_cast<size_t>(fraction * inside.size()));
  std::nth_element(inside.begin(), inside.begin() + k, inside.end());
  return inside[k];
}

}  // namespace

GpuMaps EncodeGpuMaps(const Surface& surface) {
  GpuMaps maps;
  cv::Mat channel_max;
  {
    std::vector<cv::Mat> rgb;
    cv::split(surface.albedo, rgb);
    channel_max = cv::max(cv::max(rgb[0], rgb[1]), rgb[2]);
  }
  const float top = Percentile(channel_max, surface.mask, 0.995);
  maps.albedo_scale = top > 1e-12f ? 1.f / top : 1.f;
  cv::Mat albedo8;
  surface.albedo.convertTo(albedo8, CV_8UC3, 255.0 * maps.albedo_scale);
  cv::Mat gloss(surface.albedo.size(), CV_8UC1, cv::Scalar(255));
  std::vector<cv::Mat> a3;
  cv::split(albedo8, a3);
  a3.push_back(gloss);
  cv::merge(a3, maps.albedo_rgba);

  const cv::Size size = surface.albedo.size();
  cv::Mat normal = surface.has_geometry ? surface.normal : cv::Mat(size, CV_32FC3, cv::Scalar(0, 0, 1));
  cv::Mat height = surface.has_geometry ? surface.height : cv::Mat::zeros(size, CV_32FC1);
  double lo = 0, hi = 0;
  cv::minMaxLoc(height, &lo, &hi, nullptr, nullptr, surface.mask);
  maps.height_offset = static_cast<float>(lo);
  maps.height_scale = hi - lo > 1e-12 ? static_cast<float>(hi - lo) : 1.f;
  cv::Mat normal8;
  normal.convertTo(normal8, CV_8UC3, 127.5, 127.5);
  cv::Mat alpha;
  height.convertTo(alpha, CV_8UC1, 255.0 / maps.height_scale, -255.0 * lo / maps.height_scale);
  std::vector<cv::Mat> n4;
  cv::split(normal8, n4);
  n4.push_back(alpha);
  cv::merge(n4, maps.normalmap_rgba);
  return maps;
}

cv::Mat RgbaToBgra(const cv::Mat& rgba) {
  cv::Mat bgra;
  cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
  return bgra;
}

}  // namespace textile::store
