#include "indexer/features/distance.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <memory>
#include <stdexcept>

#include "indexer/features/spectrum.h"

namespace textile::features {
namespace {

using Complex = std::complex<double>;

}  // namespace
double ShiftToDegrees(int shift_bins, const OrientationAxis& axis);
namespace {

void CheckCompatible(const FeatureVector& a, const FeatureVector& b) {
  if (a.values.size() != b.values.size() || a.data != b.data || a.method != b.method ||
      a.parts != b.parts) {
    throw std::invalid_argument("feature vectors differ in data type, method or layout (" +
                                ToString(a.data) + "/" + ToString(a.method) + " vs " +
                                ToString(b.data) + "/" + ToString(b.method) + ")");
  }
}

void CheckAxis(size_t size, const OrientationAxis& axis) {
  const size_t period = size_t(axis.length) * axis.stride;
  if (axis.length <= 0 || axis.stride <= 0 || size % period != 0) {
    throw std::invalid_argument("part size is not a whole number of axis blocks");
  }
}

// Calls fn(sequence start, stride) for every (block, lane) sequence along the axis.
template <typename Fn>
void ForEachSequence(size_t size, const OrientationAxis& axis, Fn fn) {
  const size_t block = size_t(axis.length) * axis.stride;
  for (size_t b = 0; b < size / block; ++b)
    for (int j = 0; j < axis.stride; ++j) fn(b * block + j);
}


std::vector<Part> PartsOf(const FeatureVector& v) {
  if (!v.parts.empty()) return v.parts;
  return {{v.method, 0, int(v.values.size()), v.axis}};
}

struct HalfSpectra {
  int sequences = 0;
  const Complex* bins = nullptr;  // sequences x (n / 2 + 1)
  double norm_sq = 0;
};

// Per-thread FFT scratch (no allocation per comparison in a search loop).
struct FftScratch {
  int n = 0;
  std::unique_ptr<FftwBuffer<double>> real;
  std::unique_ptr<FftwBuffer<fftw_complex>> half, acc;
  void Fit(int size) {
    if (n >= size) return;
    n = size;
    real = std::make_unique<FftwBuffer<double>>(size);
    half = std::make_unique<FftwBuffer<fftw_complex>>(size / 2 + 1);
    acc = std::make_unique<FftwBuffer<fftw_complex>>(size / 2 + 1);
  }
};
FftScratch& Scratch() {
  thread_local FftScratch scratch;
  return scratch;
}

// The process-wide plans, remembered per thread so a search loop takes no lock per comparison.
fftw_plan R2cPlan(int n) {
  thread_local std::map<int, fftw_plan> local;
  fftw_plan& plan = local[n];
  if (plan == nullptr) plan = FftPlans::R2c1d(n);
  return plan;
}
fftw_plan C2rPlan(int n) {
  thread_local std::map<int, fftw_plan> local;
  fftw_plan& plan = local[n];
  if (plan == nullptr) plan = FftPlans::C2r1d(n);
  return plan;
}

// The half spectrum of every (block, lane) sequence of a part, and its squared norm.
std::vector<Complex> SpectrumBins(std::span<const float> a, const OrientationAxis& axis,
                                  double* norm_sq, int* sequences) {
  const int n = axis.length, s = axis.stride, h = n / 2 + 1;
  FftScratch& scratch = Scratch();
  scratch.Fit(n);
  std::vector<Complex> bins;
  *norm_sq = 0;
  *sequences = 0;
  ForEachSequence(a.size(), axis, [&](size_t start) {
    for (int k = 0; k < n; ++k) {
      const double x = a[start + size_t(k) * s];
      (*scratch.real)[k] = x;
      *norm_sq += x * x;
    }
    fftw_execute_dft_r2c(R2cPlan(n), scratch.real->data(), scratch.half->data());
    for (int k = 0; k < h; ++k) bins.emplace_back((*scratch.half)[k][0], (*scratch.half)[k][1]);
    ++*sequences;
  });
  return bins;
}

// min_m ||a - S_m b||^2 = |a|^2 + |b|^2 - 2 max_m c(m), c(m) = sum_k a(k) b(k - m)
// = IFFT(A conj(B))(m), summed over sequences in the frequency domain (linearity), then one
// inverse transform; A given, B one real-to-complex transform per sequence.
PartMatch FftMinOverShifts(const HalfSpectra& A, std::span<const float> b,
                           const OrientationAxis& axis) {
  const int n = axis.length, s = axis.stride, h = n / 2 + 1;
  FftScratch& scratch = Scratch();
  scratch.Fit(n);
  fftw_complex* acc = scratch.acc->data();
  for (int k = 0; k < h; ++k) acc[k][0] = acc[k][1] = 0;
  double norm_b = 0;
  int sequence = 0;
  ForEachSequence(b.size(), axis, [&](size_t start) {
    for (int k = 0; k < n; ++k) {
      const double y = b[start + size_t(k) * s];
      (*scratch.real)[k] = y;
      norm_b += y * y;
    }
    fftw_execute_dft_r2c(R2cPlan(n), scratch.real->data(), scratch.half->data());
    const Complex* a_bins = A.bins + size_t(sequence++) * h;
    for (int k = 0; k < h; ++k) {
      const Complex p = a_bins[k] * std::conj(Complex((*scratch.half)[k][0], (*scratch.half)[k][1]));
      acc[k][0] += p.real();
      acc[k][1] += p.imag();
    }
  });
  if (sequence != A.sequences) throw std::invalid_argument("parts differ in layout");
  fftw_execute_dft_c2r(C2rPlan(n), acc, scratch.real->data());  // overwrites acc
  int best_m = 0;
  double best_c = -INFINITY;
  for (int m = 0; m < n; ++m) {
    const double c = (*scratch.real)[m] / n;
    if (c > best_c) {
      best_c = c;
      best_m = m;
    }
  }
  const double best = std::max(0.0, A.norm_sq + norm_b - 2 * best_c);
  return {std::sqrt(best), best_m, ShiftToDegrees(best_m, axis)};
}

// One-off: the spectrum of `a` kept alive for the call.
struct OwnedSpectra {
  std::vector<Complex> bins;
  HalfSpectra view;
};
OwnedSpectra Spectrum(std::span<const float> a, const OrientationAxis& axis) {
  OwnedSpectra out;
  out.bins = SpectrumBins(a, axis, &out.view.norm_sq, &out.view.sequences);
  out.view.bins = out.bins.data();
  return out;
}
PartMatch FftMinOverShifts(const OwnedSpectra& A, std::span<const float> b,
                           const OrientationAxis& axis) {
  return FftMinOverShifts(A.view, b, axis);
}


}  // namespace

double ShiftToDegrees(int shift_bins, const OrientationAxis& axis) {
  const double period = axis.period_deg();
  double deg = shift_bins * axis.degrees_per_bin;
  deg = std::fmod(deg, period);
  if (deg < 0) deg += period;
  if (deg > period / 2) deg -= period;
  return deg;
}

double EuclideanDistance(std::span<const float> a, std::span<const float> b) {
  if (a.size() != b.size()) throw std::invalid_argument("vectors differ in length");
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double d = double(a[i]) - b[i];
    sum += d * d;
  }
  return std::sqrt(sum);
}

double EuclideanDistance(const FeatureVector& a, const FeatureVector& b) {
  CheckCompatible(a, b);
  return EuclideanDistance(std::span<const float>(a.values), std::span<const float>(b.values));
}

PartMatch MinOverShifts(std::span<const float> a, std::span<const float> b,
                        const OrientationAxis& axis, ShiftSearch search) {
  if (a.size() != b.size()) throw std::invalid_argument("parts differ in length");
  CheckAxis(a.size(), axis);
  const int n = axis.length, s = axis.stride;
  int best_m = 0;
  double best = 0;
  if (search == ShiftSearch::kAuto)
    search = n <= kScanMaxBins ? ShiftSearch::kScan : ShiftSearch::kFft;
  if (search == ShiftSearch::kScan) {
    best = INFINITY;
    for (int m = 0; m < n; ++m) {
      double sum = 0;
      ForEachSequence(a.size(), axis, [&](size_t start) {
        for (int k = 0; k < n; ++k) {
          const int src = k >= m ? k - m : k - m + n;  // (k - m) mod n, 0 <= m < n
          const double d = double(a[start + size_t(k) * s]) - b[start + size_t(src) * s];
          sum += d * d;
        }
      });
      if (sum < best) {
        best = sum;
        best_m = m;
      }
    }
  } else {
    return FftMinOverShifts(Spectrum(a, axis), b, axis);
  }
  return {std::sqrt(best), best_m, ShiftToDegrees(best_m, axis)};
}

DistanceResult OffsetInvariantDistance(const FeatureVector& a, const FeatureVector& b,
                                       ShiftSearch search) {
  CheckCompatible(a, b);
  const std::vector<Part> parts = PartsOf(a);
  return OffsetInvariantDistance(a.values, b.values, parts, a.method, search);
}

DistanceResult OffsetInvariantDistance(std::span<const float> a, std::span<const float> b,
                                       std::span<const Part> parts, Method method,
                                       ShiftSearch search) {
  return PreparedQuery(a, parts, method, search).Distance(b);
}

PreparedQuery::PreparedQuery(std::span<const float> a, std::span<const Part> parts, Method method,
                             ShiftSearch search)
    : a_(a.begin(), a.end()), parts_(parts.begin(), parts.end()), method_(method) {
  fft_.assign(parts_.size(), false);
  spectra_.resize(parts_.size());
  for (size_t p = 0; p < parts_.size(); ++p) {
    const Part& part = parts_[p];
    if (part.offset < 0 || size_t(part.offset) + part.size > a_.size())
      throw std::invalid_argument("part outside the vector");
    if (!part.axis) continue;
    CheckAxis(part.size, *part.axis);
    const ShiftSearch mode =
        search == ShiftSearch::kAuto
            ? (part.axis->length <= kScanMaxBins ? ShiftSearch::kScan : ShiftSearch::kFft)
            : search;
    if (mode != ShiftSearch::kFft) continue;
    fft_[p] = true;
    PartSpectrum& spectrum = spectra_[p];
    spectrum.bins = SpectrumBins(std::span<const float>(a_.data() + part.offset, part.size),
                                 *part.axis, &spectrum.norm_sq, &spectrum.sequences);
  }
}

DistanceResult PreparedQuery::Distance(std::span<const float> b) const {
  if (a_.size() != b.size()) throw std::invalid_argument("vectors differ in length");
  DistanceResult result;
  double sum_sq = 0;
  int lead = -1;
  result.parts.reserve(parts_.size());
  for (size_t p = 0; p < parts_.size(); ++p) {
    const Part& part = parts_[p];
    const std::span<const float> pa(a_.data() + part.offset, part.size);
    const std::span<const float> pb(b.data() + part.offset, part.size);
    PartMatch match;
    if (part.axis) {
      if (fft_[p]) {
        const PartSpectrum& sp = spectra_[p];
        match = FftMinOverShifts(HalfSpectra{sp.sequences, sp.bins.data(), sp.norm_sq}, pb,
                                 *part.axis);
      } else {
        match = MinOverShifts(pa, pb, *part.axis, ShiftSearch::kScan);
      }
      if (lead < 0 && (method_ != Method::kCombined || part.method == Method::kWedge))
        lead = int(p);
    } else {
      match.distance = EuclideanDistance(pa, pb);
    }
    sum_sq += match.distance * match.distance;
    result.parts.push_back(match);
  }
  if (lead < 0) {  // combined without a wedge part: first directional part
    for (size_t p = 0; p < parts_.size() && lead < 0; ++p)
      if (parts_[p].axis) lead = int(p);
  }
  result.distance = std::sqrt(sum_sq);
  if (lead >= 0) {
    result.shift_bins = result.parts[lead].shift_bins;
    result.rotation_deg = result.parts[lead].rotation_deg;
  }
  return result;
}

std::vector<float> InvariantEmbedding(const FeatureVector& v) {
  std::vector<float> out(v.values.size());
  const std::vector<Part> parts = PartsOf(v);
  InvariantEmbedding(v.values, parts, out);
  return out;
}

void InvariantEmbedding(std::span<const float> values, std::span<const Part> parts,
                        std::span<float> out) {
  if (out.size() != values.size()) throw std::invalid_argument("embedding size differs");
  std::copy(values.begin(), values.end(), out.begin());
  for (const Part& part : parts) {
    if (!part.axis) continue;
    const OrientationAxis& axis = *part.axis;
    CheckAxis(part.size, axis);
    if (part.offset < 0 || size_t(part.offset) + part.size > values.size())
      throw std::invalid_argument("part outside the vector");
    const int n = axis.length, s = axis.stride;
    FftScratch& scratch = Scratch();
    scratch.Fit(n);
    const double norm = std::sqrt(double(n));
    ForEachSequence(part.size, axis, [&](size_t start) {
      for (int k = 0; k < n; ++k) (*scratch.real)[k] = values[part.offset + start + size_t(k) * s];
      // A real sequence's spectrum is Hermitian: |X_k| = |X_{n-k}| comes from the half spectrum.
      fftw_execute_dft_r2c(R2cPlan(n), scratch.real->data(), scratch.half->data());
      for (int k = 0; k < n; ++k) {
        const fftw_complex& x = (*scratch.half)[k <= n / 2 ? k : n - k];
        out[part.offset + start + size_t(k) * s] = float(std::sqrt(x[0] * x[0] + x[1] * x[1]) / norm);
      }
    });
  }
}

double RotationInvariantLowerBound(const FeatureVector& a, const FeatureVector& b) {
  CheckCompatible(a, b);
  const std::vector<float> ea = InvariantEmbedding(a), eb = InvariantEmbedding(b);
  return EuclideanDistance(std::span<const float>(ea), std::span<const float>(eb));
}

}  // namespace textile::features
