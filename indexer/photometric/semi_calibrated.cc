#include "indexer/photometric/semi_calibrated.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>

namespace textile::photometric {
namespace {

// Two rounds: the first from the fit under the starting intensities, the second from the fit under
// the first estimate. Measured on DiLiGenT cat from all-ones intensities, against the calibrated
// ones: 5.3 % mean error after one round, 3.75 % after two, then 5.2, 6.6, 7.7, 8.6 % after 3-6:
// later rounds drift as the selection follows the non-Lambertian part of the sample (ball settles
// in two, 1.7 %).
constexpr int kMaxRounds = 2;
constexpr double kTolerance = 5e-3;  // largest relative change of an intensity in a round
constexpr int kMinEvidence = 16;     // selected observations of a light in the whole sample
// Per pixel, of the lit unsaturated observations: drop the darkest (cast shadows) and the
// brightest (highlights); keep a pixel only with enough left to say something about t (three
// observations fit b exactly and leave no residual).
constexpr double kDropDarkest = 0.15;
constexpr double kDropBrightest = 0.20;
constexpr int kMinKept = 6;
constexpr float kLuma[3] = {0.299f, 0.587f, 0.114f};  // as photometric_stereo.cc

// Accumulates, for every channel c, S_c = sum_p D_p (1 - P_p) D_p (n x n, row-major; each
// symmetric pair once, at (i, j) or (j, i)) and the selected observations per light, over this
// part's solved pixels.
struct Normal {
  std::vector<double> s;       // 3 n^2: channel-major S_c
  std::vector<double> counts;  // n
};

Normal Accumulate(const PhotometricSample& sample, const PsResult& fit) {
  const int n = sample.num_lights();
  Normal total{std::vector<double>(3 * n * n, 0.0), std::vector<double>(n, 0.0)};
  std::vector<int> pixels;
  const uchar* solved = fit.mask.ptr<uchar>();
  for (int idx = 0; idx < static_cast<int>(fit.mask.total()); ++idx)
    if (solved[idx]) pixels.push_back(idx);
  std::vector<const cv::Vec3f*> images(n);
  for (int i = 0; i < n; ++i) images[i] = sample.images[i].ptr<cv::Vec3f>();
  std::mutex mutex;
  cv::parallel_for_(cv::Range(0, static_cast<int>(pixels.size())), [&](const cv::Range& range) {
    Normal local{std::vector<double>(3 * n * n, 0.0), std::vector<double>(n, 0.0)};
    std::vector<int> lit;
    std::vector<float> luma(n);
    for (int k = range.start; k < range.end; ++k) {
      const int idx = pixels[k];
      const cv::Vec3d normal(fit.normal.ptr<cv::Vec3f>()[idx]);
      lit.clear();
      for (int i = 0; i < n; ++i) {
        const cv::Vec3f v = images[i][idx];
        if (std::max({v[0], v[1], v[2]}) >= kSaturation) continue;
        if (sample.light_directions[i].dot(normal) <= kMinShading) continue;
        const cv::Vec3d e = sample.light_intensities[i];
        luma[i] = static_cast<float>(kLuma[0] * v[0] / e[0] + kLuma[1] * v[1] / e[1] +
                                     kLuma[2] * v[2] / e[2]);
        lit.push_back(i);
      }
      std::sort(lit.begin(), lit.end(), [&](int a, int b) { return luma[a] < luma[b]; });
      const int m = static_cast<int>(lit.size());
      const int first = static_cast<int>(kDropDarkest * m);
      const int last = m - static_cast<int>(kDropBrightest * m);
      if (last - first < kMinKept) continue;
      const std::vector<int> kept(lit.begin() + first, lit.begin() + last);
      cv::Matx33d ltl = cv::Matx33d::zeros();
      for (int i : kept) ltl += sample.light_directions[i] * sample.light_directions[i].t();
      const cv::Matx33d inv = ltl.inv(cv::DECOMP_CHOLESKY);
      for (size_t a = 0; a < kept.size(); ++a) {
        const int i = kept[a];
        const cv::Vec3d gi = inv * sample.light_directions[i];
        const cv::Vec3f vi = images[i][idx];
        local.counts[i] += 1;
        for (size_t b = a; b < kept.size(); ++b) {  // one triangle; EstimateIntensities mirrors it
          const int j = kept[b];
          const double residual_op = (i == j ? 1.0 : 0.0) - gi.dot(sample.light_directions[j]);
          const cv::Vec3f vj = images[j][idx];
          for (int c = 0; c < 3; ++c)
            local.s[(static_cast<size_t>(c) * n + i) * n + j] += residual_op * vi[c] * vj[c];
        }
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    for (size_t q = 0; q < total.s.size(); ++q) total.s[q] += local.s[q];
    for (int i = 0; i < n; ++i) total.counts[i] += local.counts[i];
  }, 16);
  return total;
}

}  // namespace

std::vector<cv::Vec3d> EstimateIntensities(const PhotometricSample& sample, const PsResult& fit,
                                           const SampleReduction& whole) {
  const int n = sample.num_lights();
  Normal normal = Accumulate(sample, fit);
  whole.Sum(&normal.s);
  whole.Sum(&normal.counts);
  // Accumulate adds each pair (i, j) once, at (i, j) or (j, i): the symmetric sum of the two.
  for (int c = 0; c < 3; ++c) {
    double* s = &normal.s[static_cast<size_t>(c) * n * n];
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) s[i * n + j] = s[j * n + i] = s[i * n + j] + s[j * n + i];
  }
  std::vector<int> active;
  for (int i = 0; i < n; ++i)
    if (normal.counts[i] >= kMinEvidence) active.push_back(i);
  std::vector<cv::Vec3d> estimate = sample.light_intensities;
  const int m = static_cast<int>(active.size());
  if (m < 4) return estimate;
  for (int c = 0; c < 3; ++c) {
    cv::Mat s(m, m, CV_64F);
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b)
        s.at<double>(a, b) = normal.s[(static_cast<size_t>(c) * n + active[a]) * n + active[b]];
    cv::Mat values, vectors;
    cv::eigen(s, values, vectors);  // descending: the last row is the smallest eigenvalue's
    cv::Mat t = vectors.row(m - 1).clone();
    if (cv::sum(t)[0] < 0) t = -t;
    double minimum = 0;
    cv::minMaxLoc(t, &minimum);
    if (!(minimum > 0)) continue;  // no consistent solution for this channel: keep it as it was
    // The same mean over the active lights as before: only their ratios are determined.
    double before = 0, after = 0;
    for (int a = 0; a < m; ++a) {
      before += sample.light_intensities[active[a]][c];
      after += 1.0 / t.at<double>(a);
    }
    for (int a = 0; a < m; ++a) estimate[active[a]][c] = before / after / t.at<double>(a);
  }
  return estimate;
}

PsResult SolveSemiCalibrated(const PhotometricSample& sample, const PsOptions& options,
                             const SampleReduction& whole) {
  const int n = sample.num_lights();
  PhotometricSample work = sample;  // shares the images; only the intensities change
  if (static_cast<int>(work.light_intensities.size()) != n)
    work.light_intensities.assign(n, cv::Vec3d(1, 1, 1));
  PsResult fit = SolvePhotometricStereo(work, options, whole);
  int round = 1;
  for (;; ++round) {
    std::vector<cv::Vec3d> next = EstimateIntensities(work, fit, whole);
    double change = 0;
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c)
        change = std::max(change, std::abs(next[i][c] / work.light_intensities[i][c] - 1));
    work.light_intensities = std::move(next);
    fit = SolvePhotometricStereo(work, options, whole);
    if (change < kTolerance || round == kMaxRounds) break;
  }
  fit.estimated_intensities = work.light_intensities;
  fit.intensity_rounds = round;
  return fit;
}

}  // namespace textile::photometric
