// FeatureExtractor::ExtractReference: the thesis's per-filter path (§7.6.3, eqs. 7.6.3.2-5),
// kept apart from the Parseval path it checks. Everything here is double precision on the full
// complex plane: no half-spectrum bookkeeping, no sparse weights.
#include <algorithm>
#include <complex>

#include "indexer/features/channels.h"
#include "indexer/features/feature_extractor.h"
#include "indexer/features/filter_set.h"
#include "indexer/features/method_registry.h"
#include "indexer/features/polarogram.h"
#include "indexer/features/vector_assembly.h"

namespace textile::features {
namespace {

constexpr int kLanes = FilterSet::kLanes;
using Complex = std::complex<double>;

// O = sum_xy |e(x, y)|^2 with e = IFFT(F H) (FFTW's inverse is unnormalised: divide by N).
double FilterOutput(const std::vector<Complex>& f, const cv::Mat& h, FftwBuffer<fftw_complex>& in,
                    FftwBuffer<fftw_complex>& out, fftw_plan inverse) {
  const size_t n = f.size();
  const Complex* hp = reinterpret_cast<const Complex*>(h.ptr<double>());
  for (size_t i = 0; i < n; ++i) {
    const Complex r = f[i] * hp[i];
    in[i][0] = r.real();
    in[i][1] = r.imag();
  }
  fftw_execute_dft(inverse, in.data(), out.data());
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const double re = out[i][0] / n, im = out[i][1] / n;
    sum += re * re + im * im;
  }
  return sum;
}

}  // namespace

std::vector<FeatureVector> FeatureExtractor::ExtractReference(
    const Surface& surface, std::span<const DataType> data_types,
    std::span<const Method> methods) const {
  // Same validation and data-type selection as Extract (empty-output calls are cheap).
  (void)Extract(surface, data_types, std::span<const Method>{});
  std::vector<DataType> present;
  for (DataType d : data_types)
    if (HasData(surface, d)) present.push_back(d);
  const int rows = surface.albedo.rows, cols = surface.albedo.cols;
  const std::shared_ptr<const FilterSet> set = GetFilterSet(rows, cols);
  const SpectrumGeometry& g = set->geometry();
  const size_t n = g.num_pixels();
  const std::vector<double>* window =
      options_.window == Window::kCircularTukey ? &set->window() : nullptr;

  // Full complex spectra of every lane (eq. 7.6.3.2).
  std::vector<std::vector<Complex>> lanes(kLanes);
  FftwBuffer<fftw_complex> in(n), out(n);
  const fftw_plan forward = FftPlans::C2c(rows, cols, FFTW_FORWARD);
  const fftw_plan inverse = FftPlans::C2c(rows, cols, FFTW_BACKWARD);
  for (DataType d : present) {
    const std::vector<std::vector<double>> channels = PrepareChannels(surface, d, window);
    std::vector<std::vector<Complex>> spectra;
    for (const std::vector<double>& ch : channels) {
      for (size_t i = 0; i < n; ++i) {
        in[i][0] = ch[i];
        in[i][1] = 0;
      }
      fftw_execute_dft(forward, in.data(), out.data());
      std::vector<Complex> s(n);
      for (size_t i = 0; i < n; ++i) s[i] = {out[i][0], out[i][1]};
      spectra.push_back(std::move(s));
    }
    if (d == DataType::kNormal) {
      std::vector<Complex> l(n), t(n);
      for (int row = 0; row < rows; ++row) {
        for (int kx = 0; kx < cols; ++kx) {
          const size_t i = size_t(row) * cols + kx;
          LongitudinalTransverse(g.DirU(kx), g.DirV(row), spectra[0][i], spectra[1][i], &l[i],
                                 &t[i]);
        }
      }
      spectra[0] = std::move(l);
      spectra[1] = std::move(t);
    }
    for (size_t k = 0; k < spectra.size(); ++k) lanes[Lane(d, int(k))] = std::move(spectra[k]);
  }

  std::vector<double> energies(size_t(set->num_filters()) * kLanes, 0.0);
  std::vector<double> polarogram(size_t(kPolarogramBins) * kLanes, 0.0);
  // "combined" wants everything; a bank is filtered when a wanted method reads it.
  const bool combined = AnyFrom(methods, MethodSource::kCombined);
  auto bank_wanted = [&](Method bank) {
    for (const MethodSpec& spec : kMethodRegistry) {
      const bool wanted = combined || std::find(methods.begin(), methods.end(), spec.method) !=
                                          methods.end();
      if (wanted && spec.source == MethodSource::kFilterBank && spec.bank == bank) return true;
    }
    return false;
  };
  for (const MethodSpec& owner : kMethodRegistry) {
    if (!owner.owns_filters() || !bank_wanted(owner.method)) continue;
    const Method m = owner.method;
    for (int f = set->Offset(m); f < set->Offset(m) + set->Count(m); ++f) {
      const cv::Mat h = set->FullResponse(f);  // eq. 7.6.3.2 for the filter
      for (int lane = 0; lane < kLanes; ++lane) {
        if (lanes[lane].empty()) continue;
        energies[size_t(f) * kLanes + lane] = FilterOutput(lanes[lane], h, in, out, inverse);
      }
    }
  }
  if (combined || AnyFrom(methods, MethodSource::kPolarogram)) {
    // The lookup table of §7.6.10 as 360 indicator filters, each filtered on its own.
    std::vector<int> bin_of(n);
    for (int row = 0; row < rows; ++row)
      for (int kx = 0; kx < cols; ++kx)
        bin_of[size_t(row) * cols + kx] = PolarogramBin(g.U(kx), g.V(row));
    cv::Mat h(rows, cols, CV_64FC2);
    for (int b = 0; b < kPolarogramBins; ++b) {
      for (size_t i = 0; i < n; ++i) h.ptr<cv::Vec2d>()[i] = {bin_of[i] == b ? 1.0 : 0.0, 0.0};
      for (int lane = 0; lane < kLanes; ++lane) {
        if (lanes[lane].empty()) continue;
        polarogram[size_t(b) * kLanes + lane] = FilterOutput(lanes[lane], h, in, out, inverse);
      }
    }
  }
  return AssembleVectors(surface, present, methods, *set, energies.data(), polarogram.data(),
                         options_.histogram);
}

}  // namespace textile::features
