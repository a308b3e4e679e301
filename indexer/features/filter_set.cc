#include "indexer/features/filter_set.h"

#include <algorithm>
#include <cmath>
#include <list>
#include <mutex>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "indexer/features/method_registry.h"
#include "indexer/features/polarogram.h"

namespace textile::features {
namespace {

// Circular Tukey window: 1 inside half the inscribed radius, a raised-cosine taper to 0 at the
// inscribed circle. Radially symmetric, so a rotated texture gives a rotated windowed image.
std::vector<double> CircularWindow(int rows, int cols) {
  std::vector<double> w(size_t(rows) * cols);
  const double cy = (rows - 1) / 2.0, cx = (cols - 1) / 2.0;
  const double radius = std::max(std::min(rows, cols) / 2.0, 1.0);
  double sum_sq = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double rho = std::hypot(r - cy, c - cx) / radius;
      double v = 0;
      if (rho <= 0.5) {
        v = 1;
      } else if (rho < 1) {
        v = 0.5 * (1 + std::cos(M_PI * (rho - 0.5) / 0.5));
      }
      w[size_t(r) * cols + c] = v;
      sum_sq += v * v;
    }
  }
  const double scale = sum_sq > 0 ? std::sqrt(double(rows) * cols / sum_sq) : 1.0;
  for (double& v : w) v *= scale;
  return w;
}

}  // namespace

cv::Mat WrapKernel(const cv::Mat& kernel, int rows, int cols) {
  cv::Mat out = cv::Mat::zeros(rows, cols, CV_64FC1);
  const int hr = kernel.rows / 2, hc = kernel.cols / 2;
  for (int r = 0; r < kernel.rows; ++r) {
    const int y = ((r - hr) % rows + rows) % rows;
    for (int c = 0; c < kernel.cols; ++c) {
      const int x = ((c - hc) % cols + cols) % cols;
      out.at<double>(y, x) += kernel.at<double>(r, c);
    }
  }
  return out;
}

FilterSet::FilterSet(int rows, int cols) : geometry_{rows, cols} {
  const SpectrumGeometry& g = geometry_;
  const int hc = g.half_cols();
  first_run_.push_back(0);
  std::vector<double> half(g.num_half_bins());
  FftwBuffer<double> spatial(g.num_pixels());
  FftwBuffer<fftw_complex> spectrum(g.num_half_bins());
  const fftw_plan r2c = FftPlans::R2c(rows, cols);
  bank_offset_.fill(-1);
  bank_count_.fill(0);
  std::vector<std::vector<FilterSpec>> banks;
  size_t total_filters = 0;
  for (const MethodSpec& method : kMethodRegistry) {
    banks.push_back(method.owns_filters() ? method.filters() : std::vector<FilterSpec>{});
    total_filters += banks.back().size();
  }
  // Room for every weight a filter could keep, so the weights are never moved while they grow
  // (12 M of them at 512 x 512: the moves and the fresh pages they touched were ~25 % of the
  // build, perf). Only the pages written are ever touched.
  weights_.reserve(total_filters * g.num_half_bins());
  // Each half bin's polar frequency, and its conjugate partner's, for the polar-form filters and
  // the polarogram's bins.
  std::vector<double> radius(g.num_half_bins()), angle(g.num_half_bins());
  std::vector<double> mirror_radius(g.num_half_bins()), mirror_angle(g.num_half_bins());
  polar_bin_.resize(g.num_half_bins());
  polar_mirror_bin_.assign(g.num_half_bins(), -1);
  for (int row = 0; row < rows; ++row) {
    for (int kx = 0; kx < hc; ++kx) {
      const size_t i = size_t(row) * hc + kx;
      radius[i] = std::hypot(g.U(kx), g.V(row));
      angle[i] = FrequencyAngleDeg(g.U(kx), g.V(row));
      polar_bin_[i] = PolarogramBinAt(radius[i], angle[i]);
      if (!g.IsMirroredColumn(kx)) continue;
      const double mu = g.U(g.MirrorCol(kx)), mv = g.V(g.MirrorRow(row));
      mirror_radius[i] = std::hypot(mu, mv);
      mirror_angle[i] = FrequencyAngleDeg(mu, mv);
      polar_mirror_bin_[i] = PolarogramBinAt(mirror_radius[i], mirror_angle[i]);
    }
  }
  for (size_t m = 0; m < kMethodRegistry.size(); ++m) {
    const MethodSpec& method = kMethodRegistry[m];
    if (!method.owns_filters()) continue;
    bank_offset_[size_t(method.method)] = num_filters();
    for (FilterSpec& spec : banks[m]) {
      if (spec.is_kernel()) {
        const cv::Mat wrapped = WrapKernel(spec.kernel, rows, cols);
        std::copy(wrapped.ptr<double>(), wrapped.ptr<double>() + g.num_pixels(), spatial.data());
        fftw_execute_dft_r2c(r2c, spatial.data(), spectrum.data());
        for (int row = 0; row < rows; ++row) {
          for (int kx = 0; kx < hc; ++kx) {
            const fftw_complex& h = spectrum[size_t(row) * hc + kx];
            const double p = h[0] * h[0] + h[1] * h[1];
            half[size_t(row) * hc + kx] = g.IsMirroredColumn(kx) ? 2 * p : p;
          }
        }
      } else {  // frequency-defined: the banks give them in polar form (PolarFilter)
        for (int row = 0; row < rows; ++row) {
          for (int kx = 0; kx < hc; ++kx) {
            const size_t i = size_t(row) * hc + kx;
            const double h = spec.polar_response(radius[i], angle[i]);
            double w = h * h;
            if (g.IsMirroredColumn(kx)) {
              const double hm = spec.polar_response(mirror_radius[i], mirror_angle[i]);
              w += hm * hm;
            }
            half[i] = w;
          }
        }
      }
      AddFilter(half);
      filters_.push_back(std::move(spec));
    }
    bank_count_[size_t(method.method)] = num_filters() - bank_offset_[size_t(method.method)];
  }
  window_ = CircularWindow(rows, cols);
  BuildBlocks();
}

void FilterSet::AddFilter(const std::vector<double>& half) {
  const double max_w = *std::max_element(half.begin(), half.end());
  const double cutoff = max_w * kWeightCutoff;
  const int n = int(half.size());
  for (int i = 0; i < n;) {
    if (!(half[i] > cutoff)) {
      ++i;
      continue;
    }
    int j = i;
    while (j < n && half[j] > cutoff) ++j;
    runs_.push_back({i, j - i, int(weights_.size())});
    for (int k = i; k < j; ++k) weights_.push_back(float(half[k]));
    i = j;
  }
  first_run_.push_back(int(runs_.size()));
}

int FilterSet::Offset(Method method) const {
  const MethodSpec& spec = Spec(method);
  return spec.source == MethodSource::kFilterBank ? bank_offset_[size_t(spec.bank)] : -1;
}

int FilterSet::Count(Method method) const {
  const MethodSpec& spec = Spec(method);
  return spec.source == MethodSource::kFilterBank ? bank_count_[size_t(spec.bank)] : 0;
}

namespace {

// One run's dot product with the 8 interleaved lanes: acc[c] += sum_i w[i] p[8 i + c]. Products
// are summed in float over chunks of kChunk weights (bounded rounding, ~1e-7 relative) and the
// chunks in double, so the result agrees with the double-precision reference to ~1e-7 while the
// inner loop is one 8-wide float FMA per weight. AVX2 + FMA when the CPU has it (checked once),
// portable C++ otherwise.
constexpr int kChunk = 16;

void AccumulateRunPortable(const float* __restrict w, const float* __restrict p, int length,
                           double* __restrict acc) {
  constexpr int kLanes = FilterSet::kLanes;
  for (int i0 = 0; i0 < length; i0 += kChunk) {
    const int i1 = std::min(length, i0 + kChunk);
    float a[kLanes] = {};
    for (int i = i0; i < i1; ++i) {
      const float wi = w[i];
      const float* pi = p + size_t(i) * kLanes;
      for (int c = 0; c < kLanes; ++c) a[c] += wi * pi[c];
    }
    for (int c = 0; c < kLanes; ++c) acc[c] += a[c];
  }
}

#if defined(__x86_64__)
__attribute__((target("avx2,fma"))) void AccumulateRunAvx2(const float* __restrict w,
                                                           const float* __restrict p, int length,
                                                           double* __restrict acc) {
  __m256d acc_lo = _mm256_loadu_pd(acc), acc_hi = _mm256_loadu_pd(acc + 4);
  for (int i0 = 0; i0 < length; i0 += kChunk) {
    const int i1 = std::min(length, i0 + kChunk);
    // Four independent accumulators hide the FMA latency (one chain would stall on it).
    __m256 a0 = _mm256_setzero_ps(), a1 = _mm256_setzero_ps();
    __m256 a2 = _mm256_setzero_ps(), a3 = _mm256_setzero_ps();
    int i = i0;
    for (; i + 3 < i1; i += 4) {
      const float* pi = p + size_t(i) * 8;
      a0 = _mm256_fmadd_ps(_mm256_broadcast_ss(w + i), _mm256_loadu_ps(pi), a0);
      a1 = _mm256_fmadd_ps(_mm256_broadcast_ss(w + i + 1), _mm256_loadu_ps(pi + 8), a1);
      a2 = _mm256_fmadd_ps(_mm256_broadcast_ss(w + i + 2), _mm256_loadu_ps(pi + 16), a2);
      a3 = _mm256_fmadd_ps(_mm256_broadcast_ss(w + i + 3), _mm256_loadu_ps(pi + 24), a3);
    }
    for (; i < i1; ++i) {
      a0 = _mm256_fmadd_ps(_mm256_broadcast_ss(w + i), _mm256_loadu_ps(p + size_t(i) * 8), a0);
    }
    a0 = _mm256_add_ps(_mm256_add_ps(a0, a1), _mm256_add_ps(a2, a3));
    acc_lo = _mm256_add_pd(acc_lo, _mm256_cvtps_pd(_mm256_castps256_ps128(a0)));
    acc_hi = _mm256_add_pd(acc_hi, _mm256_cvtps_pd(_mm256_extractf128_ps(a0, 1)));
  }
  _mm256_storeu_pd(acc, acc_lo);
  _mm256_storeu_pd(acc + 4, acc_hi);
}
#endif

using AccumulateFn = void (*)(const float*, const float*, int, double*);

AccumulateFn PickAccumulate() {
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return AccumulateRunAvx2;
#endif
  return AccumulateRunPortable;
}

}  // namespace

void FilterSet::BuildBlocks() {
  std::vector<std::vector<BlockRun>> per_block((geometry_.num_half_bins() + kBlockBins - 1) /
                                               kBlockBins);
  for (int f = 0; f < num_filters(); ++f) {
    for (int r = first_run_[f]; r < first_run_[f + 1]; ++r) {
      const Run& run = runs_[r];
      for (int s = run.start; s < run.start + run.length;) {
        const int block = s / kBlockBins;
        const int e = std::min(run.start + run.length, (block + 1) * kBlockBins);
        per_block[block].push_back({f, s, e - s, run.weight + (s - run.start)});
        s = e;
      }
    }
  }
  for (const auto& b : per_block) block_runs_.insert(block_runs_.end(), b.begin(), b.end());
}

void FilterSet::Energies(const float* power, double* energies,
                         std::span<const Method> methods) const {
  std::vector<char> wanted(num_filters(), methods.empty() ? 1 : 0);
  for (Method m : methods) {
    const int off = Offset(m);
    if (off >= 0) std::fill(wanted.begin() + off, wanted.begin() + off + Count(m), 1);
  }
  static const AccumulateFn accumulate = PickAccumulate();
  std::vector<double> acc(size_t(num_filters()) * kLanes, 0.0);
  for (const BlockRun& run : block_runs_) {
    if (!wanted[run.filter]) continue;
    accumulate(weights_.data() + run.weight, power + size_t(run.start) * kLanes, run.length,
               &acc[size_t(run.filter) * kLanes]);
  }
  const double inv_n = 1.0 / geometry_.num_pixels();
  for (int f = 0; f < num_filters(); ++f) {
    if (!wanted[f]) continue;
    for (int c = 0; c < kLanes; ++c)
      energies[size_t(f) * kLanes + c] = acc[size_t(f) * kLanes + c] * inv_n;
  }
}

void FilterSet::Polarogram(const float* power, double* out) const {
  std::fill(out, out + size_t(kPolarogramBins) * kLanes, 0.0);
  const int n = geometry_.num_half_bins();
  for (int i = 0; i < n; ++i) {
    const float* p = power + size_t(i) * kLanes;
    if (polar_bin_[i] >= 0) {
      double* o = out + size_t(polar_bin_[i]) * kLanes;
      for (int c = 0; c < kLanes; ++c) o[c] += p[c];
    }
    if (polar_mirror_bin_[i] >= 0) {
      double* o = out + size_t(polar_mirror_bin_[i]) * kLanes;
      for (int c = 0; c < kLanes; ++c) o[c] += p[c];
    }
  }
  const double inv_n = 1.0 / geometry_.num_pixels();
  for (int i = 0; i < kPolarogramBins * kLanes; ++i) out[i] *= inv_n;
}

cv::Mat FilterSet::FullResponse(int f) const {
  const SpectrumGeometry& g = geometry_;
  const FilterSpec& spec = filters_[f];
  cv::Mat h(g.rows, g.cols, CV_64FC2);
  if (spec.is_kernel()) {
    const cv::Mat wrapped = WrapKernel(spec.kernel, g.rows, g.cols);
    FftwBuffer<fftw_complex> in(g.num_pixels()), out(g.num_pixels());
    for (int i = 0; i < g.num_pixels(); ++i) {
      in[i][0] = wrapped.ptr<double>()[i];
      in[i][1] = 0;
    }
    fftw_execute_dft(FftPlans::C2c(g.rows, g.cols, FFTW_FORWARD), in.data(), out.data());
    std::copy(&out[0][0], &out[0][0] + 2 * size_t(g.num_pixels()), h.ptr<double>());
  } else {
    for (int row = 0; row < g.rows; ++row) {
      for (int kx = 0; kx < g.cols; ++kx) {
        h.at<cv::Vec2d>(row, kx) = {spec.response(g.U(kx), g.V(row)), 0.0};
      }
    }
  }
  return h;
}

std::shared_ptr<const FilterSet> GetFilterSet(int rows, int cols) {
  static std::mutex mutex;
  // Most recently used first; at most kMaxCachedSizes sets stay cached (a set is ~185 bytes per
  // pixel: 48 MB at 512 x 512). Evicted sets live on while callers hold them.
  static std::list<std::shared_ptr<const FilterSet>> cache;
  {
    std::lock_guard lock(mutex);
    for (auto it = cache.begin(); it != cache.end(); ++it) {
      if ((*it)->geometry().rows == rows && (*it)->geometry().cols == cols) {
        cache.splice(cache.begin(), cache, it);
        return cache.front();
      }
    }
  }
  // Built outside the lock (FFTW planning takes its own lock); a rare duplicate build is harmless.
  auto set = std::make_shared<const FilterSet>(rows, cols);
  std::lock_guard lock(mutex);
  cache.push_front(set);
  if (cache.size() > kMaxCachedSizes) cache.pop_back();
  return set;
}

}  // namespace textile::features
