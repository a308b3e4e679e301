#include "indexer/features/channels.h"

#include <cmath>

#include "indexer/core/sample_error.h"

namespace textile::features {

const cv::Mat& SourceMap(const Surface& surface, DataType data) {
  static const cv::Mat kEmpty;
  switch (data) {
    case DataType::kAlbedo: return surface.albedo;
    case DataType::kNormal: return surface.has_geometry ? surface.normal : kEmpty;
    case DataType::kGradient: return surface.has_geometry ? surface.gradient : kEmpty;
  }
  return kEmpty;
}

bool HasData(const Surface& surface, DataType data) { return !SourceMap(surface, data).empty(); }

cv::Mat ValidMask(const Surface& surface, DataType data) {
  const cv::Mat& map = SourceMap(surface, data);
  cv::Mat valid(map.rows, map.cols, CV_8UC1);
  const int nc = map.channels();
  const bool has_mask = !surface.mask.empty() && surface.mask.size() == map.size();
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

std::vector<std::vector<double>> PrepareChannels(const Surface& surface, DataType data,
                                                 const std::vector<double>* window) {
  const cv::Mat& map = SourceMap(surface, data);
  if (map.empty() || map.depth() != CV_32F || map.channels() != NumChannels(data)) {
    throw SampleError(surface.id, ToString(data) + " map missing or not float with " +
                                      std::to_string(NumChannels(data)) + " channels");
  }
  const cv::Mat valid = ValidMask(surface, data);
  const int nc = map.channels(), rows = map.rows, cols = map.cols;
  std::vector<double> sum(nc, 0.0);
  long count = 0;
  for (int r = 0; r < rows; ++r) {
    const float* p = map.ptr<float>(r);
    const uchar* v = valid.ptr<uchar>(r);
    for (int c = 0; c < cols; ++c) {
      if (!v[c]) continue;
      ++count;
      for (int k = 0; k < nc; ++k) sum[k] += p[c * nc + k];
    }
  }
  if (count == 0) {
    throw SampleError(surface.id, "no valid " + ToString(data) +
                                      " pixel (all masked out, NaN or Inf)");
  }
  std::vector<std::vector<double>> channels(nc, std::vector<double>(size_t(rows) * cols));
  for (int k = 0; k < nc; ++k) {
    const double mean = sum[k] / count;
    std::vector<double>& out = channels[k];
    for (int r = 0; r < rows; ++r) {
      const float* p = map.ptr<float>(r);
      const uchar* v = valid.ptr<uchar>(r);
      for (int c = 0; c < cols; ++c) {
        const size_t i = size_t(r) * cols + c;
        const double x = v[c] ? double(p[c * nc + k]) : mean;
        out[i] = window ? mean + (x - mean) * (*window)[i] : x;
      }
    }
  }
  return channels;
}

void LongitudinalTransverse(double u, double v, std::complex<double> fx, std::complex<double> fy,
                            std::complex<double>* fl, std::complex<double>* ft) {
  const double r = std::hypot(u, v);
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
