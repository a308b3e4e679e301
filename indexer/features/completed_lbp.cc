#include "indexer/features/completed_lbp.h"

#include <cmath>

namespace textile::features {
namespace {

// The mean grey level of the counted centres (CLBP_C's threshold c_I).
double CentreMean(const PatternImage& image, int i) {
  return cv::mean(image.grey, image.centres[i])[0];
}

// The histogram of one radius: S (P + 2 bins), then the joint M/C ((P + 2) x 2).
std::vector<double> RadiusHistogram(const PatternImage& image, int i) {
  const CircularNeighbours neighbours(kLbpRadii[i]);
  const int n = neighbours.points(), b = neighbours.border();
  const cv::Mat& centres = image.centres[i];
  const int rows = image.grey.rows, cols = image.grey.cols;
  cv::Mat signs(image.grey.size(), CV_32S, cv::Scalar(0));
  cv::Mat magnitudes(image.grey.size(), CV_32S, cv::Scalar(0));
  cv::Mat d;
  // Pass 1: the sign bits and the sum of m_p over the counted centres.
  double sum_m = 0;
  for (int p = 0; p < n; ++p) {
    neighbours.Differences(image.grey, p, &d);
    for (int y = b; y < rows - b; ++y) {
      const double* dp = d.ptr<double>(y);
      const uchar* cp = centres.ptr<uchar>(y);
      uint32_t* sp = signs.ptr<uint32_t>(y);
      double row_sum = 0;
      for (int x = b; x < cols - b; ++x) {
        sp[x] |= uint32_t(dp[x] >= -image.tau) << p;
        row_sum += cp[x] ? std::abs(dp[x]) : 0.0;
      }
      sum_m += row_sum;
    }
  }
  const double count = cv::countNonZero(centres);
  std::vector<double> hist(ClbpBins(n), 0.0);
  if (count == 0) return hist;
  const double c_m = sum_m / (count * n), c_i = CentreMean(image, i);
  // Pass 2: the magnitude bits against c_M.
  for (int p = 0; p < n; ++p) {
    neighbours.Differences(image.grey, p, &d);
    for (int y = b; y < rows - b; ++y) {
      const double* dp = d.ptr<double>(y);
      uint32_t* mp = magnitudes.ptr<uint32_t>(y);
      for (int x = b; x < cols - b; ++x) mp[x] |= uint32_t(std::abs(dp[x]) >= c_m) << p;
    }
  }
  const int s_bins = Riu2Bins(n);
  for (int y = b; y < rows - b; ++y) {
    const uint32_t* sp = signs.ptr<uint32_t>(y);
    const uint32_t* mp = magnitudes.ptr<uint32_t>(y);
    const uchar* cp = centres.ptr<uchar>(y);
    const double* g = image.grey.ptr<double>(y);
    for (int x = b; x < cols - b; ++x) {
      if (!cp[x]) continue;
      hist[Riu2Code(sp[x], n)] += 1;
      hist[s_bins + Riu2Code(mp[x], n) * 2 + (g[x] >= c_i ? 1 : 0)] += 1;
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
