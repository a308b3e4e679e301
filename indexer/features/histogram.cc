#include "indexer/features/histogram.h"

#include <algorithm>
#include <cmath>

#include "indexer/core/sample_error.h"
#include "indexer/features/channels.h"

namespace textile::features {
namespace {

// Clamped to [0, 1] first (no int overflow for huge values); truncation is floor there.
int Bin(double v, int bins) { return std::min(int(std::clamp(v, 0.0, 1.0) * bins), bins - 1); }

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
  const long count = cv::countNonZero(valid);
  if (count == 0) {
    throw SampleError(surface.id, "no valid " + ToString(data) + " pixel for the histogram");
  }
  auto for_each_valid = [&](auto fn) {
    for (int r = 0; r < map.rows; ++r) {
      const float* p = map.ptr<float>(r);
      const uchar* v = valid.ptr<uchar>(r);
      for (int c = 0; c < map.cols; ++c)
        if (v[c]) fn(p + c * nc);
    }
  };
  std::vector<double> counts(kHistogramBins, 0.0);
  switch (data) {
    case DataType::kAlbedo: {
      // The exact percentile in two linear passes (a full sort or selection over every R, G, B
      // value costs more than the histogram): count the values into kCoarse bins over
      // [0, max], then select within the one bin that holds the k-th value.
      constexpr int kCoarse = 4096;
      float max_value = 0;
      for_each_valid([&](const float* p) { max_value = std::max({max_value, p[0], p[1], p[2]}); });
      const long total = 3 * count;
      const long k = std::min(total - 1, long(options.albedo_percentile / 100.0 * (total - 1)));
      double percentile = 0;
      if (max_value > 0) {
        const double to_bin = (kCoarse - 1e-3) / max_value;
        auto coarse = [&](float v) { return std::clamp(int(v * to_bin), 0, kCoarse - 1); };
        std::vector<long> hist(kCoarse, 0);
        for_each_valid([&](const float* p) {
          for (int c = 0; c < 3; ++c) ++hist[coarse(p[c])];
        });
        int bin = 0;
        long below = 0;
        while (below + hist[bin] <= k) below += hist[bin++];
        std::vector<float> values;
        values.reserve(hist[bin]);
        for_each_valid([&](const float* p) {
          for (int c = 0; c < 3; ++c)
            if (coarse(p[c]) == bin) values.push_back(p[c]);
        });
        std::nth_element(values.begin(), values.begin() + (k - below), values.end());
        percentile = values[k - below];
      }
      const double scale = percentile > 0 ? 1.0 / percentile : 1.0;
      for_each_valid(
          [&](const float* p) { counts[CubeBin(p[0] * scale, p[1] * scale, p[2] * scale)] += 1; });
      break;
    }
    case DataType::kNormal: {
      double c = 1, s = 0;
      if (options.canonical_normals) {
        double sxx = 0, syy = 0, sxy = 0;
        for_each_valid([&](const float* p) {
          sxx += double(p[0]) * p[0];
          syy += double(p[1]) * p[1];
          sxy += double(p[0]) * p[1];
        });
        const double alpha = 0.5 * std::atan2(2 * sxy, sxx - syy);
        c = std::cos(alpha);
        s = std::sin(alpha);
        double m3 = 0;
        for_each_valid([&](const float* p) {
          const double x = c * p[0] + s * p[1];
          m3 += x * x * x;
        });
        if (m3 < 0) {
          c = -c;
          s = -s;
        }
      }
      for_each_valid([&](const float* p) {
        const double nx = c * p[0] + s * p[1], ny = -s * p[0] + c * p[1];
        counts[CubeBin((nx + 1) / 2, (ny + 1) / 2, (p[2] + 1.0) / 2)] += 1;
      });
      break;
    }
    case DataType::kGradient:
      for_each_valid(
          [&](const float* p) { counts[Bin(p[0] / options.gradient_max, kHistogramBins)] += 1; });
      break;
  }
  return counts;
}

}  // namespace textile::features
