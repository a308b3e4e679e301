#include "indexer/features/histogram.h"

#include <algorithm>
#include <cmath>

#include "indexer/core/sample_error.h"
#include "indexer/features/channels.h"

namespace textile::features {
namespace {

int Bin(double v, int bins) { return std::clamp(int(std::floor(v * bins)), 0, bins - 1); }

int CubeBin(double a, double b, double c) {
  constexpr int k = kHistogramBinsPerAxis;
  return (Bin(a, k) * k + Bin(b, k)) * k + Bin(c, k);
}

}  // namespace

std::vector<double> HistogramCounts(const Surface& surface, DataType data,
                                    const HistogramOptions& options) {
  const cv::Mat& map = SourceMap(surface, data);
  if (map.empty() || map.depth() != CV_32F || map.channels() != NumChannels(data)) {
    throw SampleError(surface.id, ToString(data) + " map missing or not float");
  }
  const cv::Mat valid = ValidMask(surface, data);
  const int nc = map.channels();
  std::vector<const float*> pixels;
  pixels.reserve(size_t(map.rows) * map.cols);
  for (int r = 0; r < map.rows; ++r) {
    const float* p = map.ptr<float>(r);
    const uchar* v = valid.ptr<uchar>(r);
    for (int c = 0; c < map.cols; ++c) {
      if (v[c]) pixels.push_back(p + c * nc);
    }
  }
  if (pixels.empty()) {
    throw SampleError(surface.id, "no valid " + ToString(data) + " pixel for the histogram");
  }
  std::vector<double> counts(kHistogramBins, 0.0);
  switch (data) {
    case DataType::kAlbedo: {
      std::vector<float> values;
      values.reserve(pixels.size() * 3);
      for (const float* p : pixels) values.insert(values.end(), p, p + 3);
      const size_t k = std::min(values.size() - 1,
                                size_t(options.albedo_percentile / 100.0 * (values.size() - 1)));
      std::nth_element(values.begin(), values.begin() + k, values.end());
      const double scale = values[k] > 0 ? 1.0 / values[k] : 1.0;
      for (const float* p : pixels) counts[CubeBin(p[0] * scale, p[1] * scale, p[2] * scale)] += 1;
      break;
    }
    case DataType::kNormal: {
      double c = 1, s = 0;
      if (options.canonical_normals) {
        double sxx = 0, syy = 0, sxy = 0;
        for (const float* p : pixels) {
          sxx += double(p[0]) * p[0];
          syy += double(p[1]) * p[1];
          sxy += double(p[0]) * p[1];
        }
        const double alpha = 0.5 * std::atan2(2 * sxy, sxx - syy);
        c = std::cos(alpha);
        s = std::sin(alpha);
        double m3 = 0;
        for (const float* p : pixels) m3 += std::pow(c * p[0] + s * p[1], 3);
        if (m3 < 0) {
          c = -c;
          s = -s;
        }
      }
      for (const float* p : pixels) {
        const double nx = c * p[0] + s * p[1], ny = -s * p[0] + c * p[1];
        counts[CubeBin((nx + 1) / 2, (ny + 1) / 2, (p[2] + 1.0) / 2)] += 1;
      }
      break;
    }
    case DataType::kGradient:
      for (const float* p : pixels) counts[Bin(p[0] / options.gradient_max, kHistogramBins)] += 1;
      break;
  }
  return counts;
}

}  // namespace textile::features
