#include "indexer/features/channels.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "indexer/core/sample_error.h"

namespace textile::features {
namespace {

// True when no float of the map is NaN or Inf (exponent bits all set); branch-free, so it
// vectorises (cv::checkRange is several times slower here).
bool AllFinite(const cv::Mat& map) {
  uint32_t bad = 0;
  for (int r = 0; r < map.rows; ++r) {
    const uint32_t* p = map.ptr<uint32_t>(r);
    const int n = map.cols * map.channels();
    uint32_t row_bad = 0;
    for (int i = 0; i < n; ++i) row_bad |= uint32_t((p[i] & 0x7f800000u) == 0x7f800000u);
    bad |= row_bad;
  }
  return bad == 0;
}

}  // namespace

const cv::Mat& SourceMap(const Surface& surface, DataType data) {
  static const cv::Mat kEmpty;
  switch (data) {
    case DataType::kAlbedo:
      return surface.albedo;
    case DataType::kNormal:
      return surface.has_geometry ? surface.normal : kEmpty;
    case DataType::kGradient:
      return surface.has_geometry ? surface.gradient : kEmpty;
  }
  return kEmpty;
}

bool HasData(const Surface& surface, DataType data) { return !SourceMap(surface, data).empty(); }

cv::Mat ValidMask(const Surface& surface, DataType data) {
  const cv::Mat& map = SourceMap(surface, data);
  const bool has_mask = !surface.mask.empty() && surface.mask.size() == map.size();
  if (AllFinite(map)) {  // the common case
    return has_mask ? (surface.mask != 0) : cv::Mat(map.size(), CV_8UC1, cv::Scalar(255));
  }
  cv::Mat valid(map.rows, map.cols, CV_8UC1);
  const int nc = map.channels();
  for (int r = 0; r < map.rows; ++r) {
    const float* p = map.ptr<float>(r);
    uchar* v = valid.ptr<uchar>(r);
    for (int c = 0; c < map.cols; ++c) {
      bool ok = !has_mask || surface.mask.at<uchar>(r, c) != 0;
      for (int k = 0; k < nc && ok; ++k) ok = std::isfinite(p[c * nc + k]);
      v[c] = ok ? 255 : 0;
    }
  }
  return valid;
}

void PrepareChannels(const Surface& surface, DataType data, const std::vector<double>* window,
                     std::span<double* const> out) {
  const cv::Mat& map = SourceMap(surface, data);
  if (map.empty() || map.depth() != CV_32F || map.channels() != NumChannels(data)) {
    throw SampleError(surface.id, ToString(data) + " map missing or not float with " +
                                      std::to_string(NumChannels(data)) + " channels");
  }
  if (out.size() != size_t(map.channels())) {
    throw std::invalid_argument("PrepareChannels: one output per channel");
  }
  const cv::Mat valid = ValidMask(surface, data);
  const int nc = map.channels(), rows = map.rows, cols = map.cols;
  const long count = cv::countNonZero(valid);
  if (count == 0) {
    throw SampleError(surface.id,
                      "no valid " + ToString(data) + " pixel (all masked out, NaN or Inf)");
  }
  double mean[3] = {0, 0, 0};
  if (count == long(rows) * cols) {
    const cv::Scalar sum = cv::sum(map);
    for (int k = 0; k < nc; ++k) mean[k] = sum[k] / count;
  } else {
    for (int r = 0; r < rows; ++r) {
      const float* p = map.ptr<float>(r);
      const uchar* v = valid.ptr<uchar>(r);
      for (int c = 0; c < cols; ++c)
        if (v[c])
          for (int k = 0; k < nc; ++k) mean[k] += p[c * nc + k];
    }
    for (int k = 0; k < nc; ++k) mean[k] /= count;
  }
  // One pass: de-interleave, fill invalid pixels with the mean, window the deviation.
  for (int r = 0; r < rows; ++r) {
    const float* p = map.ptr<float>(r);
    const uchar* v = valid.ptr<uchar>(r);
    const double* w = window ? window->data() + size_t(r) * cols : nullptr;
    for (int k = 0; k < nc; ++k) {
      double* o = out[k] + size_t(r) * cols;
      const double m = mean[k];
      for (int c = 0; c < cols; ++c) {
        const double x = v[c] ? double(p[c * nc + k]) - m : 0.0;
        o[c] = w ? m + x * w[c] : m + x;
      }
    }
  }
}

std::vector<std::vector<double>> PrepareChannels(const Surface& surface, DataType data,
                                                 const std::vector<double>* window) {
  const cv::Mat& map = SourceMap(surface, data);
  std::vector<std::vector<double>> channels(NumChannels(data), std::vector<double>(map.total()));
  std::vector<double*> out;
  for (auto& ch : channels) out.push_back(ch.data());
  PrepareChannels(surface, data, window, out);
  return channels;
}

void LongitudinalTransverse(double u, double v, std::complex<double> fx, std::complex<double> fy,
                            std::complex<double>* fl, std::complex<double>* ft) {
  const double r = std::sqrt(u * u + v * v);  // no overflow concern: |u|, |v| <= 1
  if (r == 0) {
    *fl = std::sqrt(std::norm(fx) + std::norm(fy));
    *ft = 0;
    return;
  }
  const double cu = u / r, cv = v / r;
  *fl = cu * fx + cv * fy;
  *ft = -cv * fx + cu * fy;
}

}  // namespace textile::features
