#include "indexer/features/completed_lbp.h"

#include <cmath>

namespace textile::features {
namespace {

// The mean grey level of the counted centres (CLBP_C's threshold c_I).
double CentreMean(const PatternImage& image, int i) {
  return cv::mean(image.grey, image.centres[i])[0];
}

// The histogram of one radius: S (P + 2 bins), then the joint M/C ((P + 2) x 2). Two passes
// row by row: the signs and the sum of m_p, then (c_M known) the magnitudes and the codes.
std::vector<double> RadiusHistogram(const PatternImage& image, int i) {
  const CircularNeighbours neighbours(kLbpRadii[i]);
  const int n = neighbours.points(), b = neighbours.border();
  const cv::Mat& centres = image.centres[i];
  const int rows = image.grey.rows, cols = image.grey.cols;
  std::vector<double> hist(ClbpBins(n), 0.0);
  const double count = cv::countNonZero(centres);
  if (count == 0) return hist;
  std::vector<double> d(cols);
  std::vector<uint64_t> bits(cols);  // 64-bit lanes, as the doubles compared
  double sum_m = 0;
  for (int y = b; y < rows - b; ++y) {
    const uchar* cp = centres.ptr<uchar>(y);
    for (int p = 0; p < n; ++p) {
      neighbours.RowDifferences(image.grey, y, p, d.data());
      const double* dp = d.data();
      double row_sum = 0;
      for (int x = b; x < cols - b; ++x) row_sum += cp[x] ? std::abs(dp[x]) : 0.0;
      sum_m += row_sum;
    }
  }
  const double c_m = sum_m / (count * n), c_i = CentreMean(image, i), minus_tau = -image.tau;
  const int s_bins = Riu2Bins(n);
  std::vector<uint64_t> magnitudes(cols);
  for (int y = b; y < rows - b; ++y) {
    std::fill(bits.begin(), bits.end(), 0);
    std::fill(magnitudes.begin(), magnitudes.end(), 0);
    for (int p = 0; p < n; ++p) {
      neighbours.RowDifferences(image.grey, y, p, d.data());
      const double* dp = d.data();
      const uint64_t bit = uint64_t(1) << p;
      uint64_t* sp = bits.data();
      uint64_t* mp = magnitudes.data();
      for (int x = b; x < cols - b; ++x) {
        sp[x] |= dp[x] >= minus_tau ? bit : 0;
        mp[x] |= std::abs(dp[x]) >= c_m ? bit : 0;
      }
    }
    const uchar* cp = centres.ptr<uchar>(y);
    const double* g = image.grey.ptr<double>(y);
    for (int x = b; x < cols - b; ++x) {
      if (!cp[x]) continue;
      hist[Riu2Code(uint32_t(bits[x]), n)] += 1;
      hist[s_bins + Riu2Code(uint32_t(magnitudes[x]), n) * 2 + (g[x] >= c_i ? 1 : 0)] += 1;
    }
  }
  return hist;
}

}  // namespace

std::vector<double> ClbpCounts(const Surface& surface, DataType data) {
  const PatternImage image = MakePatternImage(surface, data);
  std::vector<double> counts;
  counts.reserve(kClbpBins);
  for (int i = 0; i < int(kLbpRadii.size()); ++i) {
    const std::vector<double> h = RadiusHistogram(image, i);
    counts.insert(counts.end(), h.begin(), h.end());
  }
  return counts;
}

}  // namespace textile::features
