#include "indexer/photometric/photometric_stereo.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <mutex>
#include <sstream>

#include <opencv2/core.hpp>

#include "indexer/photometric/light_subset.h"
#include "indexer/photometric/reconstruct_error.h"

namespace textile::photometric {
namespace {

// Rec. 601 luma weights (cv::COLOR_RGB2GRAY). Measured on DiLiGenT, all 96 images divided by
// the light intensities: ball 4.17 deg, cat 8.41 deg, the published Woodham baseline.
constexpr float kLuma[3] = {0.299f, 0.587f, 0.114f};

// Robust mode (chosen by measuring on DiLiGenT ball and cat, docs/design.md, "Photometric stereo
// and integration"): start from an order-statistic selection (drop the darkest observations, likely
// shadowed, and the brightest, likely specular), then iterate: fit Lambertian, reject observations
// whose residual exceeds kRejectSigmas robust standard deviations of the kept set (cast shadows,
// highlights, interreflections) or whose predicted shading l.n is below kMinShading (attached
// shadow and grazing light, where real BRDFs depart most from Lambert).
constexpr int kMinLightsForOrderStatistics = 6;
constexpr double kDropDarkest = 0.25;
constexpr double kDropBrightest = 0.20;
constexpr int kIterations = 5;
constexpr double kRejectSigmas = 1.5;
constexpr float kShadowFloor = 0.05f;  // of the brightest kept observation
// Whole-image check (robust mode, N >= 8): an image is dropped when its median relative residual
// is more than 5 robust sigmas and 10 % away from the other images'. Simulated on DiLiGenT cat with
// 20 images given a wrong intensity (x 0.6): 7.96 -> 6.17 deg; the clean ball and cat captures
// (largest image bias 5.5 %) lose no image.
constexpr int kMinLightsForImageCheck = 8;
constexpr double kImageOutlierSigmas = 5.0;
constexpr double kImageOutlierBias = 0.10;

// Observations of the masked pixels, pixel-major: luma[p * N + i], rgb[(p * N + i) * 3 + c].
struct Observations {
  int num_lights = 0;
  std::vector<int> pixel_index;  // row * width + col of each masked pixel
  std::vector<float> luma;
  std::vector<float> rgb;
  std::vector<uint8_t> saturated;  // saturated[p * N + i]: a channel at the sensor's full scale
};

Observations Gather(const PhotometricSample& sample) {
  Observations obs;
  const int n = sample.num_lights();
  obs.num_lights = n;
  obs.pixel_index.reserve(sample.mask.total());
  for (int y = 0; y < sample.mask.rows; ++y) {
    const uchar* m = sample.mask.ptr<uchar>(y);
    for (int x = 0; x < sample.mask.cols; ++x)
      if (m[x]) obs.pixel_index.push_back(y * sample.mask.cols + x);
  }
  const size_t pixels = obs.pixel_index.size();
  obs.luma.resize(pixels * n);
  obs.rgb.resize(pixels * n * 3);
  obs.saturated.resize(pixels * n);
  std::vector<const cv::Vec3f*> images(n);
  std::vector<cv::Vec3f> inverse_intensity(n);
  for (int i = 0; i < n; ++i) {
    images[i] = sample.images[i].ptr<cv::Vec3f>();
    const cv::Vec3d e = sample.light_intensities[i];
    inverse_intensity[i] = cv::Vec3f(float(1 / e[0]), float(1 / e[1]), float(1 / e[2]));
  }
  // Transpose image-major input into pixel-major blocks that stay in cache.
  constexpr int kBlock = 256;
  const int blocks = static_cast<int>((pixels + kBlock - 1) / kBlock);
  cv::parallel_for_(cv::Range(0, blocks), [&](const cv::Range& range) {
    for (int blk = range.start; blk < range.end; ++blk) {
      const size_t begin = static_cast<size_t>(blk) * kBlock, end = std::min(pixels, begin + kBlock);
      for (int i = 0; i < n; ++i) {
        const cv::Vec3f* image = images[i];
        const cv::Vec3f inv = inverse_intensity[i];
        for (size_t p = begin; p < end; ++p) {
          const cv::Vec3f v = image[obs.pixel_index[p]];
          float* rgb = &obs.rgb[(p * n + i) * 3];
          rgb[0] = v[0] * inv[0];
          rgb[1] = v[1] * inv[1];
          rgb[2] = v[2] * inv[2];
          obs.luma[p * n + i] = kLuma[0] * rgb[0] + kLuma[1] * rgb[1] + kLuma[2] * rgb[2];
          obs.saturated[p * n + i] = std::max({v[0], v[1], v[2]}) >= kSaturation;
        }
      }
    }
  });
  return obs;
}

// Solves the 3x3 normal equations A b = r of the selected observations (A symmetric).
bool Solve3x3(const double a[6], const double r[3], double b[3]) {
  // a = {a00, a01, a02, a11, a12, a22}
  const double c00 = a[3] * a[5] - a[4] * a[4];
  const double c01 = a[2] * a[4] - a[1] * a[5];
  const double c02 = a[1] * a[4] - a[2] * a[3];
  const double det = a[0] * c00 + a[1] * c01 + a[2] * c02;
  const double scale = a[0] * a[3] * a[5];
  if (!(std::abs(det) > 1e-12 * std::max(scale, 1e-300))) return false;
  const double c11 = a[0] * a[5] - a[2] * a[2];
  const double c12 = a[1] * a[2] - a[0] * a[4];
  const double c22 = a[0] * a[3] - a[1] * a[1];
  b[0] = (c00 * r[0] + c01 * r[1] + c02 * r[2]) / det;
  b[1] = (c01 * r[0] + c11 * r[1] + c12 * r[2]) / det;
  b[2] = (c02 * r[0] + c12 * r[1] + c22 * r[2]) / det;
  return true;
}

// Least-squares b = rho n over the observations with use[i] set.
bool FitSelected(const std::vector<cv::Vec3d>& lights, const float* y, const uint8_t* use,
                 double b[3]) {
  double a[6] = {0, 0, 0, 0, 0, 0}, r[3] = {0, 0, 0};
  int count = 0;
  for (size_t i = 0; i < lights.size(); ++i) {
    if (!use[i]) continue;
    const cv::Vec3d& l = lights[i];
    a[0] += l[0] * l[0]; a[1] += l[0] * l[1]; a[2] += l[0] * l[2];
    a[3] += l[1] * l[1]; a[4] += l[1] * l[2]; a[5] += l[2] * l[2];
    r[0] += l[0] * y[i]; r[1] += l[1] * y[i]; r[2] += l[2] * y[i];
    ++count;
  }
  return count >= 3 && Solve3x3(a, r, b);
}

}  // namespace

PsMethod ParsePsMethod(const std::string& name) { return kPsMethodNames.Parse(name); }

std::string ToString(PsMethod method) { return std::string(kPsMethodNames.Name(method)); }

double LightConditionNumber(const std::vector<cv::Vec3d>& lights) {
  if (lights.size() < 3) return std::numeric_limits<double>::infinity();
  cv::Mat l(static_cast<int>(lights.size()), 3, CV_64F);
  for (size_t i = 0; i < lights.size(); ++i)
    for (int k = 0; k < 3; ++k) l.at<double>(static_cast<int>(i), k) = lights[i][k];
  cv::Mat w;
  cv::SVD::compute(l, w, cv::SVD::NO_UV);
  const double lo = w.at<double>(2), hi = w.at<double>(0);
  return lo > 0 ? hi / lo : std::numeric_limits<double>::infinity();
}

namespace {

// One fit over the pixels this process holds, with its sums for the whole-sample statistics.
struct Fit {
  PsResult result;
  double squared_residuals = 0, used_observations = 0, solved_pixels = 0;
};

// Refuses a sample whose lights cannot give a fit; otherwise returns the lights' condition
// number. Refusals here depend on the lights alone, so every part of a sample refuses alike.
double CheckLights(const PhotometricSample& sample, const PsOptions& options) {
  if (sample.albedo_only)
    throw ReconstructError(sample.id, ReconstructFailure::kBadInput,
                           "photometric stereo needs lights; this is an albedo-only image");
  const int n = sample.num_lights();
  if (n < 3)
    throw ReconstructError(sample.id, ReconstructFailure::kBadInput,
                           "photometric stereo needs at least 3 lights, got " + std::to_string(n));
  const double condition_number = LightConditionNumber(sample.light_directions);
  if (!(condition_number <= options.max_condition_number)) {
    std::ostringstream cause;
    cause << "light directions are near coplanar: condition number " << condition_number
          << " exceeds " << options.max_condition_number
          << " (add lights at a different slant, or raise --max-condition)";
    throw ReconstructError(sample.id, ReconstructFailure::kIllConditioned, cause.str());
  }
  return condition_number;
}

// The fit's output maps. Each pixel writes only its own element, so threads share them without
// locks.
struct FitMaps {
  cv::Vec3f* normal = nullptr;
  cv::Vec3f* albedo = nullptr;
  uchar* mask = nullptr;
};

// Zeroed normal, albedo and mask maps of the sample's size in `result`.
FitMaps AllocateMaps(cv::Size size, PsResult* result) {
  result->normal = cv::Mat::zeros(size, CV_32FC3);
  result->albedo = cv::Mat::zeros(size, CV_32FC3);
  result->mask = cv::Mat::zeros(size, CV_8UC1);
  return {result->normal.ptr<cv::Vec3f>(), result->albedo.ptr<cv::Vec3f>(),
          result->mask.ptr<uchar>()};
}

// Sums over the solved pixels: squared luma residuals, observations used, pixels solved.
struct FitSums {
  double squared = 0, used = 0;
  long solved = 0;
};

// The sums of every range of pixels, added by the worker threads as they finish.
class SharedSums {
 public:
  void Add(const FitSums& range) {
    std::lock_guard<std::mutex> lock(mutex_);
    sums_.squared += range.squared;
    sums_.used += range.used;
    sums_.solved += range.solved;
  }
  const FitSums& sums() const { return sums_; }

 private:
  std::mutex mutex_;
  FitSums sums_;
};

// Least squares uses every observation, so b = L^+ y with one pseudo-inverse for all pixels.
// Pixel-parallel: each pixel's fit is independent.
void SolveLeastSquares(const Observations& obs, const std::vector<cv::Vec3d>& lights,
                       const FitMaps& maps, SharedSums* totals) {
  const int n = obs.num_lights;
  cv::Matx<double, 3, 3> ltl = cv::Matx<double, 3, 3>::zeros();
  for (const cv::Vec3d& l : lights) ltl += l * l.t();
  const cv::Matx<double, 3, 3> ltl_inv = ltl.inv(cv::DECOMP_SVD);
  std::vector<cv::Vec3f> pinv(n);  // column i of L^+ = (L^T L)^-1 l_i
  for (int i = 0; i < n; ++i) pinv[i] = cv::Vec3f(ltl_inv * lights[i]);
  std::vector<cv::Vec3f> lights_f(lights.begin(), lights.end());
  const int pixels = static_cast<int>(obs.pixel_index.size());
  cv::parallel_for_(cv::Range(0, pixels), [&](const cv::Range& range) {
    FitSums sums;
    for (int p = range.start; p < range.end; ++p) {
      const float* y = &obs.luma[static_cast<size_t>(p) * n];
      const float* rgb = &obs.rgb[static_cast<size_t>(p) * n * 3];
      cv::Vec3f b(0, 0, 0);
      for (int i = 0; i < n; ++i) b += pinv[i] * y[i];
      const float rho = std::sqrt(b.dot(b));
      if (!(rho > 1e-12f) || !std::isfinite(rho)) continue;
      const cv::Vec3f nrm = b / rho;
      float num[3] = {0, 0, 0}, den = 0, res = 0;
      for (int i = 0; i < n; ++i) {
        const float s = lights_f[i].dot(nrm);
        num[0] += rgb[3 * i] * s;
        num[1] += rgb[3 * i + 1] * s;
        num[2] += rgb[3 * i + 2] * s;
        den += s * s;
        res += (y[i] - rho * s) * (y[i] - rho * s);
      }
      const int idx = obs.pixel_index[p];
      maps.normal[idx] = nrm;
      for (int c = 0; c < 3; ++c) maps.albedo[idx][c] = den > 0 ? num[c] / den : 0.f;
      maps.mask[idx] = 255;
      sums.squared += res;
      sums.used += n;
      ++sums.solved;
    }
    totals->Add(sums);
  });
}

// One thread's scratch for the robust fit of N-light pixels.
struct RobustScratch {
  explicit RobustScratch(int n) : use(n), order(n), shading(n), residual(n) {}
  std::vector<uint8_t> use;  // use[i]: observation i enters the fit
  std::vector<int> order;
  std::vector<double> shading, residual;
};

// The robust fit's starting selection of one pixel's observations `y`: drop the darkest and the
// brightest by order statistics, then the saturated ones while three remain.
void SelectByOrder(const float* y, const uint8_t* saturated, int n, RobustScratch* s) {
  std::vector<uint8_t>& use = s->use;
  std::vector<int>& order = s->order;
  std::fill(use.begin(), use.end(), 1);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return y[a] < y[b]; });
  // Order statistics need spare observations; with 4 or 5 lights dropping any leaves an
  // exact 3-light fit that cannot be checked, so only near-black ones go.
  const bool spare = n >= kMinLightsForOrderStatistics;
  int drop_dark = spare ? static_cast<int>(kDropDarkest * n) : 0;
  int drop_bright = spare ? static_cast<int>(kDropBrightest * n) : 0;
  // Observations near black are shadowed whatever their share: drop them all.
  const float brightest_kept = y[order[n - 1 - drop_bright]];
  while (drop_dark < n && y[order[drop_dark]] < kShadowFloor * brightest_kept) ++drop_dark;
  // Keep at least three observations (N = 4: drop only the darkest).
  drop_bright = std::min(drop_bright, std::max(0, n - 3 - drop_dark));
  drop_dark = std::min(drop_dark, n - 3 - drop_bright);
  for (int k = 0; k < drop_dark; ++k) use[order[k]] = 0;
  for (int k = 0; k < drop_bright; ++k) use[order[n - 1 - k]] = 0;
  int unsaturated = 0;
  for (int i = 0; i < n; ++i) unsaturated += use[i] && !saturated[i];
  if (unsaturated >= 3)
    for (int i = 0; i < n; ++i) use[i] = use[i] && !saturated[i];
}

// Iterates the fit `b` of one pixel: reject observations whose residual exceeds kRejectSigmas
// robust standard deviations, that are saturated or whose shading is at most kMinShading, and
// refit the rest; stops early when too few consistent observations remain.
void RefineByRejection(const std::vector<cv::Vec3d>& lights, const float* y,
                       const uint8_t* saturated, RobustScratch* s, double b[3]) {
  const int n = static_cast<int>(lights.size());
  std::vector<uint8_t>& use = s->use;
  std::vector<double>& shading = s->shading;
  std::vector<double>& residual = s->residual;
  for (int it = 0; it < kIterations; ++it) {
    const double rho = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    if (!(rho > 0)) break;
    double sum_sq = 0;
    int kept = 0;
    for (int i = 0; i < n; ++i) {
      shading[i] = (lights[i][0] * b[0] + lights[i][1] * b[1] + lights[i][2] * b[2]) / rho;
      residual[i] = y[i] - rho * shading[i];
      if (use[i]) sum_sq += residual[i] * residual[i], ++kept;
    }
    // Unbiased for a 3-parameter fit: kept - 3 degrees of freedom.
    const double sigma = std::sqrt(sum_sq / std::max(kept - 3, 1)) + 1e-6 * rho;
    int next = 0;
    for (int i = 0; i < n; ++i) {
      use[i] = !saturated[i] && shading[i] > kMinShading &&
               std::abs(residual[i]) < kRejectSigmas * sigma;
      next += use[i];
    }
    // Too few consistent observations: keep the previous fit rather than extrapolate.
    double nb[3];
    if (next < 3 || !FitSelected(lights, y, use.data(), nb)) {
      for (int i = 0; i < n; ++i) use[i] = shading[i] > kMinShading;
      break;
    }
    std::copy(nb, nb + 3, b);
  }
}

// Writes pixel p's normal from the fit `b` and its per-channel albedo over the used
// observations, adding its residuals to `sums`; false (nothing written) for a degenerate fit.
bool WriteRobustPixel(const Observations& obs, const std::vector<cv::Vec3d>& lights, int p,
                      const uint8_t* use, const double b[3], const FitMaps& maps,
                      FitSums* sums) {
  const int n = obs.num_lights;
  const float* y = &obs.luma[static_cast<size_t>(p) * n];
  const double rho = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  if (!(rho > 1e-12) || !std::isfinite(rho)) return false;
  const cv::Vec3d nrm(b[0] / rho, b[1] / rho, b[2] / rho);
  // Per-channel albedo for the fixed normal: rho_c = sum I_c s / sum s^2 (least squares).
  double num[3] = {0, 0, 0}, den = 0, res = 0;
  int used = 0;
  for (int i = 0; i < n; ++i) {
    if (!use[i]) continue;
    const double s = lights[i].dot(nrm);
    const float* rgb = &obs.rgb[(static_cast<size_t>(p) * n + i) * 3];
    for (int c = 0; c < 3; ++c) num[c] += rgb[c] * s;
    den += s * s;
    const double r = y[i] - rho * s;
    res += r * r;
    ++used;
  }
  const int idx = obs.pixel_index[p];
  maps.normal[idx] = cv::Vec3f(nrm);
  for (int c = 0; c < 3; ++c)
    maps.albedo[idx][c] = den > 0 ? static_cast<float>(num[c] / den) : 0.f;
  maps.mask[idx] = 255;
  sums->squared += res;
  sums->used += used;
  ++sums->solved;
  return true;
}

// The robust mode (the constants above): per pixel, the order-statistic selection, the first
// fit, the rejection iterations and the output. Pixel-parallel: each pixel's fit is independent.
void SolveRobust(const Observations& obs, const std::vector<cv::Vec3d>& lights,
                 const FitMaps& maps, SharedSums* totals) {
  const int n = obs.num_lights;
  const int pixels = static_cast<int>(obs.pixel_index.size());
  cv::parallel_for_(cv::Range(0, pixels), [&](const cv::Range& range) {
    RobustScratch scratch(n);
    FitSums sums;
    for (int p = range.start; p < range.end; ++p) {
      const float* y = &obs.luma[static_cast<size_t>(p) * n];
      const uint8_t* saturated = &obs.saturated[static_cast<size_t>(p) * n];
      SelectByOrder(y, saturated, n, &scratch);
      double b[3];
      if (!FitSelected(lights, y, scratch.use.data(), b)) continue;
      RefineByRejection(lights, y, saturated, &scratch, b);
      WriteRobustPixel(obs, lights, p, scratch.use.data(), b, maps, &sums);
    }
    totals->Add(sums);
  });
}

// Photometric stereo over the sample's pixels by options.method (robust needs N >= 4; fewer
// lights fall back to least squares).
Fit SolveOnce(const PhotometricSample& sample, const PsOptions& options) {
  Fit fit;
  fit.result.condition_number = CheckLights(sample, options);
  const Observations obs = Gather(sample);
  const FitMaps maps = AllocateMaps(sample.mask.size(), &fit.result);
  SharedSums totals;
  if (options.method == PsMethod::kRobust && sample.num_lights() >= 4)
    SolveRobust(obs, sample.light_directions, maps, &totals);
  else
    SolveLeastSquares(obs, sample.light_directions, maps, &totals);
  fit.squared_residuals = totals.sums().squared;
  fit.used_observations = totals.sums().used;
  fit.solved_pixels = static_cast<double>(totals.sums().solved);
  return fit;
}

// The fit's statistics over the whole sample; refuses a sample where no pixel solved anywhere.
PsResult Finish(Fit fit, const PhotometricSample& sample, const SampleReduction& whole) {
  std::vector<double> totals = {fit.squared_residuals, fit.used_observations, fit.solved_pixels};
  whole.Sum(&totals);
  const double total_sq = totals[0], total_used = totals[1];
  PsResult& result = fit.result;
  result.pixels = static_cast<int>(totals[2]);
  if (result.pixels == 0)
    throw ReconstructError(sample.id, ReconstructFailure::kNoSolvablePixel,
                           "no pixel could be solved (all observations dark or inconsistent)");
  result.rms_residual = total_used > 0 ? std::sqrt(total_sq / total_used) : 0;
  result.rejected_fraction =
      1.0 - total_used / (static_cast<double>(result.pixels) * sample.num_lights());
  return std::move(fit.result);
}

// Images whose lit, unsaturated pixels are all brighter or darker than the fit predicts carry a
// wrong light direction or intensity (or a corrupt exposure), which no per-pixel rejection can
// see: flag those whose median relative residual is a robust outlier among the images. The
// medians are taken over the whole sample (`whole`), so every part of it drops the same images.
std::vector<int> InconsistentImages(const PhotometricSample& sample, const PsResult& fit,
                                    const SampleReduction& whole) {
  const int n = sample.num_lights();
  std::vector<int> pixels;
  for (int idx = 0; idx < static_cast<int>(fit.mask.total()); idx += 1)
    if (fit.mask.ptr<uchar>()[idx]) pixels.push_back(idx);
  std::vector<std::vector<float>> relative(n);
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const cv::Vec3f* image = sample.images[i].ptr<cv::Vec3f>();
      const cv::Vec3d e = sample.light_intensities[i];
      const cv::Vec3f l(sample.light_directions[i]);
      for (int idx : pixels) {
        const cv::Vec3f v = image[idx];
        if (std::max({v[0], v[1], v[2]}) >= kSaturation) continue;
        const float shading = l.dot(fit.normal.ptr<cv::Vec3f>()[idx]);
        if (shading <= kMinShading) continue;
        const cv::Vec3f a = fit.albedo.ptr<cv::Vec3f>()[idx];
        const float predicted = shading * (kLuma[0] * a[0] + kLuma[1] * a[1] + kLuma[2] * a[2]);
        const float observed = kLuma[0] * v[0] / e[0] + kLuma[1] * v[1] / e[1] + kLuma[2] * v[2] / e[2];
        if (predicted > 1e-6f) relative[i].push_back((observed - predicted) / predicted);
      }
    }
  });
  // An image with fewer than 16 usable pixels in the whole sample gives no evidence (bias 0).
  std::vector<double> counts(n);
  for (int i = 0; i < n; ++i) counts[i] = static_cast<double>(relative[i].size());
  whole.Sum(&counts);
  std::vector<int> judged;
  std::vector<std::vector<float>> lists;
  std::vector<int64_t> median_rank;
  for (int i = 0; i < n; ++i) {
    if (counts[i] < 16) continue;
    judged.push_back(i);
    lists.push_back(std::move(relative[i]));
    median_rank.push_back(static_cast<int64_t>(counts[i]) / 2);
  }
  const std::vector<float> medians = whole.Select(&lists, median_rank);
  std::vector<double> bias(n, 0.0);
  for (size_t k = 0; k < judged.size(); ++k) bias[judged[k]] = medians[k];

  std::vector<double> sorted = bias;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  const double centre = sorted[n / 2];
  for (double& d : sorted) d = std::abs(d - centre);
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  const double spread = 1.4826 * sorted[n / 2] + 1e-9;
  std::vector<int> outliers;
  for (int i = 0; i < n; ++i)
    if (std::abs(bias[i] - centre) > kImageOutlierSigmas * spread &&
        std::abs(bias[i] - centre) > kImageOutlierBias)
      outliers.push_back(i);
  // Never drop so many that the rest could be the inconsistent ones.
  if (static_cast<int>(outliers.size()) > n / 2 - 3) outliers.clear();
  return outliers;
}

}  // namespace

PsResult SolvePhotometricStereo(const PhotometricSample& sample, const PsOptions& options,
                                const SampleReduction& whole) {
  PsResult result = Finish(SolveOnce(sample, options), sample, whole);
  if (options.method != PsMethod::kRobust || sample.num_lights() < kMinLightsForImageCheck) return result;
  const std::vector<int> dropped = InconsistentImages(sample, result, whole);
  if (dropped.empty()) return result;
  std::vector<int> kept;
  for (int i = 0, k = 0; i < sample.num_lights(); ++i) {
    if (k < static_cast<int>(dropped.size()) && dropped[k] == i) {
      ++k;
      continue;
    }
    kept.push_back(i);
  }
  // Keep the full fit when the remaining lights are too ill-conditioned to solve on their own.
  const PhotometricSample consistent = SelectLights(sample, kept);
  if (!(LightConditionNumber(consistent.light_directions) <= options.max_condition_number))
    return result;
  PsResult refit = Finish(SolveOnce(consistent, options), consistent, whole);
  refit.dropped_images = dropped;
  return refit;
}

}  // namespace textile::photometric
