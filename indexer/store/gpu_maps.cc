#include "indexer/store/gpu_maps.h"

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace textile::store {
namespace {

// The 99.5th percentile (`fraction`) of each pixel's brightest albedo channel inside the mask.
// One pass over the albedo into the values nth_element needs, where three channel images and
// their maximum were made first (the maps stage: 5.3-6.1 -> 4.3-4.6 ms CPU per 512 x 512 sample).
// `a > b ? a : b` is cv::max's own per-lane rule (_mm_max_ps), so a NaN channel is treated as it
// was.
float BrightestChannelPercentile(const cv::Mat& albedo, const cv::Mat& mask, double fraction) {
  const auto max = [](float a, float b) { return a > b ? a : b; };
  thread_local std::vector<float> inside;  // kept: fresh pages cost more than the sort (sst_batch.cc)
  inside.clear();
  inside.reserve(albedo.total());
  for (int y = 0; y < albedo.rows; ++y) {
    const cv::Vec3f* a = albedo.ptr<cv::Vec3f>(y);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
    for (int x = 0; x < albedo.cols; ++x)
      if (!m || m[x]) inside.push_back(max(max(a[x][0], a[x][1]), a[x][2]));
  }
  if (inside.empty()) return 0.f;
  const size_t k = std::min(inside.size() - 1, static_cast<size_t>(fraction * inside.size()));
  std::nth_element(inside.begin(), inside.begin() + k, inside.end());
  return inside[k];
}

}  // namespace

GpuMaps EncodeGpuMaps(const Surface& surface) {
  GpuMaps maps;
  const float top = BrightestChannelPercentile(surface.albedo, surface.mask, 0.995);
  maps.albedo_scale = top > 1e-12f ? 1.f / top : 1.f;
  cv::Mat albedo8;
  surface.albedo.convertTo(albedo8, CV_8UC3, 255.0 * maps.albedo_scale);
  cv::cvtColor(albedo8, maps.albedo_rgba, cv::COLOR_RGB2RGBA);  // alpha (gloss) 255

  const cv::Size size = surface.albedo.size();
  cv::Mat normal = surface.has_geometry ? surface.normal : cv::Mat(size, CV_32FC3, cv::Scalar(0, 0, 1));
  cv::Mat height = surface.has_geometry ? surface.height : cv::Mat::zeros(size, CV_32FC1);
  double lo = 0, hi = 0;
  cv::minMaxLoc(height, &lo, &hi, nullptr, nullptr, surface.mask);
  maps.height_offset = static_cast<float>(lo);
  maps.height_scale = hi - lo > 1e-12 ? static_cast<float>(hi - lo) : 1.f;
  cv::Mat rgba[2];  // the normal's rgb, the height's alpha: interleaved in one pass
  normal.convertTo(rgba[0], CV_8UC3, 127.5, 127.5);
  height.convertTo(rgba[1], CV_8UC1, 255.0 / maps.height_scale, -255.0 * lo / maps.height_scale);
  maps.normalmap_rgba.create(size, CV_8UC4);
  const int from_to[] = {0, 0, 1, 1, 2, 2, 3, 3};
  cv::mixChannels(rgba, 2, &maps.normalmap_rgba, 1, from_to, 4);
  return maps;
}

cv::Mat RgbaToBgra(const cv::Mat& rgba) {
  cv::Mat bgra;
  cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
  return bgra;
}

}  // namespace textile::store
