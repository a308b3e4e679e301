#include "indexer/features/feature_extractor.h"

#include <algorithm>
#include <complex>

#include "indexer/core/sample_error.h"
#include "indexer/features/channels.h"
#include "indexer/features/filter_set.h"
#include "indexer/features/method_registry.h"
#include "indexer/features/polarogram.h"
#include "indexer/features/vector_assembly.h"

namespace textile::features {
namespace {

constexpr int kLanes = FilterSet::kLanes;

void CheckSurface(const Surface& surface) {
  if (surface.albedo.empty()) throw SampleError(surface.id, "surface has no albedo map");
  if (surface.albedo.rows < kMinImageSide || surface.albedo.cols < kMinImageSide) {
    throw SampleError(surface.id,
                      "image " + std::to_string(surface.albedo.cols) + "x" +
                          std::to_string(surface.albedo.rows) + " is smaller than the minimum " +
                          std::to_string(kMinImageSide) + "x" + std::to_string(kMinImageSide));
  }
  if (!surface.mask.empty() && surface.mask.size() != surface.albedo.size()) {
    throw SampleError(surface.id, "mask size differs from the albedo's");
  }
  for (DataType d : {DataType::kNormal, DataType::kGradient}) {
    const cv::Mat& m = SourceMap(surface, d);
    if (!m.empty() && m.size() != surface.albedo.size()) {
      throw SampleError(surface.id, ToString(d) + " map size differs from the albedo's");
    }
  }
}

std::vector<DataType> Present(const Surface& surface, std::span<const DataType> wanted) {
  std::vector<DataType> out;
  for (DataType d : wanted) {
    if (HasData(surface, d) && std::find(out.begin(), out.end(), d) == out.end()) out.push_back(d);
  }
  return out;
}

bool AnySpectral(std::span<const Method> methods) {
  return std::any_of(methods.begin(), methods.end(),
                     [](Method m) { return Spec(m).from_spectrum(); });
}

}  // namespace

std::vector<DataType> FeatureExtractor::AvailableDataTypes(const Surface& surface) {
  return Present(surface, kAllDataTypes);
}

std::vector<FeatureVector> FeatureExtractor::Extract(const Surface& surface) const {
  return Extract(surface, kAllDataTypes, kAllMethods);
}

std::vector<FeatureVector> FeatureExtractor::Extract(const Surface& surface,
                                                     std::span<const DataType> data_types,
                                                     std::span<const Method> methods) const {
  CheckSurface(surface);
  const std::vector<DataType> present = Present(surface, data_types);
  const int rows = surface.albedo.rows, cols = surface.albedo.cols;
  const std::shared_ptr<const FilterSet> set = GetFilterSet(rows, cols);
  const SpectrumGeometry& g = set->geometry();
  const int bins = g.num_half_bins(), hc = g.half_cols();
  std::vector<double> energies(size_t(set->num_filters()) * kLanes, 0.0);
  std::vector<double> polarogram(size_t(kPolarogramBins) * kLanes, 0.0);
  if (AnySpectral(methods) && !present.empty()) {
    const std::vector<double>* window =
        options_.window == Window::kCircularTukey ? &set->window() : nullptr;
    std::vector<float> power(size_t(bins) * kLanes, 0.f);
    FftwBuffer<double> in0(g.num_pixels()), in1(g.num_pixels()), in2(g.num_pixels());
    double* const inputs[3] = {in0.data(), in1.data(), in2.data()};
    FftwBuffer<fftw_complex> spectra[3] = {FftwBuffer<fftw_complex>(bins),
                                           FftwBuffer<fftw_complex>(bins),
                                           FftwBuffer<fftw_complex>(bins)};
    const fftw_plan plan = FftPlans::R2c(rows, cols);
    for (DataType d : present) {
      const int nc = NumChannels(d);
      PrepareChannels(surface, d, window, std::span<double* const>(inputs, nc));
      for (int k = 0; k < nc; ++k) fftw_execute_dft_r2c(plan, inputs[k], spectra[k].data());
      if (d == DataType::kNormal) {
        for (int row = 0; row < rows; ++row) {
          const double v = g.DirV(row);
          for (int kx = 0; kx < hc; ++kx) {
            const size_t i = size_t(row) * hc + kx;
            const std::complex<double> fx(spectra[0][i][0], spectra[0][i][1]);
            const std::complex<double> fy(spectra[1][i][0], spectra[1][i][1]);
            std::complex<double> fl, ft;
            LongitudinalTransverse(g.DirU(kx), v, fx, fy, &fl, &ft);
            float* p = &power[i * kLanes];
            p[Lane(d, 0)] = float(std::norm(fl));
            p[Lane(d, 1)] = float(std::norm(ft));
            p[Lane(d, 2)] =
                float(spectra[2][i][0] * spectra[2][i][0] + spectra[2][i][1] * spectra[2][i][1]);
          }
        }
      } else {
        for (int k = 0; k < nc; ++k) {
          const int lane = Lane(d, k);
          const fftw_complex* s = spectra[k].data();
          for (int i = 0; i < bins; ++i) {
            power[size_t(i) * kLanes + lane] = float(s[i][0] * s[i][0] + s[i][1] * s[i][1]);
          }
        }
      }
    }
    // "combined" needs every bank (an empty list) and the polarogram.
    const bool combined = AnyFrom(methods, MethodSource::kCombined);
    std::vector<Method> banks;
    if (!combined) banks.assign(methods.begin(), methods.end());
    set->Energies(power.data(), energies.data(), banks);
    if (combined || AnyFrom(methods, MethodSource::kPolarogram))
      set->Polarogram(power.data(), polarogram.data());
  }
  return AssembleVectors(surface, present, methods, *set, energies.data(), polarogram.data(),
                         options_.histogram);
}

}  // namespace textile::features
