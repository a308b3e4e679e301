#include "indexer/features/local_binary_pattern.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "indexer/core/sample_error.h"
#include "indexer/features/channels.h"

namespace textile::features {
namespace {

double Round5(double v) { return std::round(v * 1e5) / 1e5; }

cv::Mat GreyOf(const cv::Mat& map, DataType data) {
  cv::Mat grey(map.rows, map.cols, CV_64F);
  const int nc = map.channels();
  for (int r = 0; r < map.rows; ++r) {
    const float* p = map.ptr<float>(r);
    double* g = grey.ptr<double>(r);
    for (int c = 0; c < map.cols; ++c) {
      const float* v = p + c * nc;
      switch (data) {
        case DataType::kAlbedo:
          g[c] = 0.299 * v[0] + 0.587 * v[1] + 0.114 * v[2];
          break;
        case DataType::kNormal:
          g[c] = v[2];
          break;
        case DataType::kGradient:
          g[c] = v[0];
          break;
      }
    }
  }
  return grey;
}

}  // namespace

PatternImage MakePatternImage(const Surface& surface, DataType data) {
  const cv::Mat& map = SourceMap(surface, data);
  if (map.empty() || map.depth() != CV_32F || map.channels() != NumChannels(data)) {
    throw SampleError(surface.id, ToString(data) + " map missing or not float");
  }
  const cv::Mat valid = ValidMask(surface, data);
  if (cv::countNonZero(valid) == 0) {
    throw SampleError(surface.id, "no valid " + ToString(data) + " pixel for the local patterns");
  }
  PatternImage image;
  image.grey = GreyOf(map, data);
  image.grey.setTo(0.0, valid == 0);  // never read by a counted centre; keeps NaN out
  double lo = 0, hi = 0;
  cv::minMaxLoc(image.grey, &lo, &hi, nullptr, nullptr, valid);
  image.tau = 1e-12 * std::max(std::abs(lo), std::abs(hi));
  for (size_t i = 0; i < kLbpRadii.size(); ++i) {
    const int side = 2 * int(std::ceil(kLbpRadii[i].radius)) + 1;
    cv::erode(valid, image.centres[i], cv::Mat::ones(side, side, CV_8U), cv::Point(-1, -1), 1,
              cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  return image;
}

CircularNeighbours::CircularNeighbours(LbpRadius radius)
    : points_(radius.points), border_(int(std::ceil(radius.radius))) {
  if (points_ % 4 != 0 || points_ < 4 || points_ > 32 || !(radius.radius > 0)) {
    throw std::invalid_argument("LBP: P must be a multiple of 4 in [4, 32] and R positive, got P " +
                                std::to_string(points_) + ", R " + std::to_string(radius.radius));
  }
  const int quarter = points_ / 4;
  taps_.resize(points_);
  for (int p = 0; p < quarter; ++p) {
    const double angle = 2 * std::numbers::pi * p / points_;
    const double ry = Round5(-radius.radius * std::sin(angle));
    const double rx = Round5(radius.radius * std::cos(angle));
    const int y0 = int(std::floor(ry)), x0 = int(std::floor(rx));
    const double fy = ry - y0, fx = rx - x0;
    const Tap corners[4] = {{y0, x0, (1 - fy) * (1 - fx)},
                            {y0, x0 + 1, (1 - fy) * fx},
                            {y0 + 1, x0, fy * (1 - fx)},
                            {y0 + 1, x0 + 1, fy * fx}};
    for (int k = 0; k < 4; ++k) {
      // A zero weight reads the centre (adds exactly 0), never a pixel beyond the box.
      taps_[p][k] = corners[k].w == 0 ? Tap{0, 0, 0.0} : corners[k];
    }
    // The same neighbour turned by 90, 180, 270 deg: (dy, dx) -> (-dx, dy).
    for (int turn = 1; turn < 4; ++turn) {
      for (int k = 0; k < 4; ++k) {
        const Tap& t = taps_[p + (turn - 1) * quarter][k];
        taps_[p + turn * quarter][k] = {-t.dx, t.dy, t.w};
      }
    }
  }
}

void CircularNeighbours::RowDifferences(const cv::Mat& grey, int y, int p, double* d) const {
  const std::array<Tap, 4>& t = taps_[p];
  const double w0 = t[0].w, w1 = t[1].w, w2 = t[2].w, w3 = t[3].w;
  const double* c = grey.ptr<double>(y);
  const double* a0 = grey.ptr<double>(y + t[0].dy) + t[0].dx;
  const double* a1 = grey.ptr<double>(y + t[1].dy) + t[1].dx;
  const double* a2 = grey.ptr<double>(y + t[2].dy) + t[2].dx;
  const double* a3 = grey.ptr<double>(y + t[3].dy) + t[3].dx;
  for (int x = border_; x < grey.cols - border_; ++x) {
    const double g = c[x];
    d[x] = w0 * (a0[x] - g) + w1 * (a1[x] - g) + w2 * (a2[x] - g) + w3 * (a3[x] - g);
  }
}

std::vector<double> LbpCounts(const Surface& surface, DataType data) {
  const PatternImage image = MakePatternImage(surface, data);
  std::vector<double> counts;
  counts.reserve(kLbpBins);
  const int rows = image.grey.rows, cols = image.grey.cols;
  const double minus_tau = -image.tau;
  std::vector<double> d(cols);
  std::vector<uint64_t> bits(cols);  // 64-bit lanes, as the doubles compared
  for (size_t i = 0; i < kLbpRadii.size(); ++i) {
    const CircularNeighbours neighbours(kLbpRadii[i]);
    const int n = neighbours.points(), b = neighbours.border();
    std::vector<double> hist(Riu2Bins(n), 0.0);
    for (int y = b; y < rows - b; ++y) {
      std::fill(bits.begin(), bits.end(), 0);
      for (int p = 0; p < n; ++p) {
        neighbours.RowDifferences(image.grey, y, p, d.data());
        const double* dp = d.data();
        const uint64_t bit = uint64_t(1) << p;
        uint64_t* bp = bits.data();
        for (int x = b; x < cols - b; ++x) bp[x] |= dp[x] >= minus_tau ? bit : 0;
      }
      const uchar* centre = image.centres[i].ptr<uchar>(y);
      for (int x = b; x < cols - b; ++x)
        if (centre[x]) hist[Riu2Code(uint32_t(bits[x]), n)] += 1;
    }
    counts.insert(counts.end(), hist.begin(), hist.end());
  }
  return counts;
}

}  // namespace textile::features
