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

// The process-wide plan, remembered per thread so a search loop takes no lock per comparison.
fftw_plan Plan1d(int n, int sign) {
  thread_local std::map<std::pair<int, int>, fftw_plan> local;
  fftw_plan& plan = local[{n, sign}];
  if (plan == nullptr) plan = FftPlans::C2c1d(n, sign);
  return plan;
}

std::vector<Part> PartsOf(const FeatureVector& v) {
  if (!v.parts.empty()) return v.parts;
  return {{v.method, 0, int(v.values.size()), v.axis}};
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
    // c(m) = sum_k a(k) b(k - m) = IFFT(A conj(B))(m), summed over sequences in the frequency
    // domain (linearity), then one inverse transform.
    // Per-thread scratch (no allocation per comparison in a search loop).
    thread_local std::vector<std::unique_ptr<FftwBuffer<fftw_complex>>> scratch;
    if (scratch.empty() || scratch[0]->size() < size_t(n)) {
      scratch.clear();
      for (int i = 0; i < 4; ++i) scratch.push_back(std::make_unique<FftwBuffer<fftw_complex>>(n));
    }
    FftwBuffer<fftw_complex>&x = *scratch[0], &fx = *scratch[1], &y = *scratch[2],
    &fy = *scratch[3];
    std::vector<Complex> acc(n, 0.0);
    const fftw_plan forward = Plan1d(n, FFTW_FORWARD);
    const fftw_plan inverse = Plan1d(n, FFTW_BACKWARD);
    double norms = 0;
    ForEachSequence(a.size(), axis, [&](size_t start) {
      for (int k = 0; k < n; ++k) {
        x[k][0] = a[start + size_t(k) * s];
        y[k][0] = b[start + size_t(k) * s];
        x[k][1] = y[k][1] = 0;
        norms += x[k][0] * x[k][0] + y[k][0] * y[k][0];
      }
      fftw_execute_dft(forward, x.data(), fx.data());
      fftw_execute_dft(forward, y.data(), fy.data());
      for (int k = 0; k < n; ++k) {
        acc[k] += Complex(fx[k][0], fx[k][1]) * std::conj(Complex(fy[k][0], fy[k][1]));
      }
    });
    for (int k = 0; k < n; ++k) {
      x[k][0] = acc[k].real();
      x[k][1] = acc[k].imag();
    }
    fftw_execute_dft(inverse, x.data(), fx.data());
    double best_c = -INFINITY;
    for (int m = 0; m < n; ++m) {
      const double c = fx[m][0] / n;
      if (c > best_c) {
        best_c = c;
        best_m = m;
      }
    }
    best = std::max(0.0, norms - 2 * best_c);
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
  if (a.size() != b.size()) throw std::invalid_argument("vectors differ in length");
  DistanceResult result;
  double sum_sq = 0;
  int lead = -1;
  result.parts.reserve(parts.size());
  for (size_t p = 0; p < parts.size(); ++p) {
    const Part& part = parts[p];
    if (part.offset < 0 || size_t(part.offset) + part.size > a.size()) {
      throw std::invalid_argument("part outside the vector");
    }
    const std::span<const float> pa(a.data() + part.offset, part.size);
    const std::span<const float> pb(b.data() + part.offset, part.size);
    PartMatch match;
    if (part.axis) {
      match = MinOverShifts(pa, pb, *part.axis, search);
      if (lead < 0 && (method != Method::kCombined || part.method == Method::kWedge))
        lead = int(p);
    } else {
      match.distance = EuclideanDistance(pa, pb);
    }
    sum_sq += match.distance * match.distance;
    result.parts.push_back(match);
  }
  if (lead < 0) {  // combined without a wedge part: first directional part
    for (size_t p = 0; p < parts.size() && lead < 0; ++p)
      if (parts[p].axis) lead = int(p);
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
  thread_local std::unique_ptr<FftwBuffer<fftw_complex>> x, fx;
  for (const Part& part : parts) {
    if (!part.axis) continue;
    const OrientationAxis& axis = *part.axis;
    CheckAxis(part.size, axis);
    if (part.offset < 0 || size_t(part.offset) + part.size > values.size())
      throw std::invalid_argument("part outside the vector");
    const int n = axis.length, s = axis.stride;
    if (!x || x->size() < size_t(n)) {
      x = std::make_unique<FftwBuffer<fftw_complex>>(n);
      fx = std::make_unique<FftwBuffer<fftw_complex>>(n);
    }
    const fftw_plan forward = Plan1d(n, FFTW_FORWARD);
    ForEachSequence(part.size, axis, [&](size_t start) {
      for (int k = 0; k < n; ++k) {
        (*x)[k][0] = values[part.offset + start + size_t(k) * s];
        (*x)[k][1] = 0;
      }
      fftw_execute_dft(forward, x->data(), fx->data());
      for (int k = 0; k < n; ++k) {
        out[part.offset + start + size_t(k) * s] =
            float(std::sqrt((*fx)[k][0] * (*fx)[k][0] + (*fx)[k][1] * (*fx)[k][1]) / std::sqrt(n));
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
