#pragma once

#include <array>
#include <memory>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "indexer/features/filter_spec.h"
#include "indexer/features/method_registry.h"
#include "indexer/features/spectrum.h"

namespace textile::features {

// Every Fourier-domain filter of the ten methods, precomputed for one image size (docs/design.md,
// "Texture features": Parseval): for each filter a sparse list of (half-spectrum bin, |H|^2 weight)
// runs, where the weight of a mirrored bin already counts its conjugate partner (|H(u)|^2 +
// |H(-u)|^2), so that
//   O = sum_xy e^2 = (1/N) sum_u |F(u)|^2 |H(u)|^2 = (1/N) sum_half P(u) w(u).
// Weights below kWeightCutoff of a filter's maximum are dropped (the energy they would carry is
// below 1e-14 of the filter's peak response: far under the 1e-6 agreement with the reference).
// Spatial kernels are placed with their centre at the origin, wrapped circularly, and
// transformed at the image size (H = FFT of the zero-padded kernel). Immutable once built.
class FilterSet {
 public:
  static constexpr int kLanes = 8;  // power spectra of up to 8 channels, interleaved per bin
  static constexpr double kWeightCutoff = 1e-14;

  FilterSet(int rows, int cols);

  const SpectrumGeometry& geometry() const { return geometry_; }
  // The banks of the methods that own filters, in registry order: ring, wedge, Gabor, Schmid,
  // Leung-Malik, MR8 (MR4 reads MR8's).
  const std::vector<FilterSpec>& filters() const { return filters_; }
  int num_filters() const { return int(filters_.size()); }
  // First filter and number of filters of the bank a method reads (-1 and 0 for methods without
  // one: histogram, polarogram, combined).
  int Offset(Method method) const;
  int Count(Method method) const;
  size_t num_weights() const { return weights_.size(); }

  // energies[f * kLanes + c] = (1/N) sum_half power[bin * kLanes + c] * w_f(bin), for the
  // filters of the wanted methods (all when `methods` is empty); others are left untouched.
  void Energies(const float* power, double* energies, std::span<const Method> methods = {}) const;
  // out[bin * kLanes + c] = (1/N) sum of power over the frequencies of polarogram bin `bin`.
  void Polarogram(const float* power, double* out) const;

  // Full-plane complex response H (CV_64FC2, rows x cols, FFT index order) of filter f, for the
  // reference path and for drawing. Kernels: complex FFT of the wrapped kernel.
  cv::Mat FullResponse(int f) const;

  // Circular Tukey window (see ExtractorOptions), rows x cols, row-major; mean of w^2 is 1.
  const std::vector<double>& window() const { return window_; }

 private:
  struct Run {
    int start;   // first half-spectrum bin
    int length;  // bins
    int weight;  // index of the first weight in weights_
  };
  void AddFilter(const std::vector<double>& half_weights);
  void BuildBlocks();

  // The runs again, cut at kBlockBins boundaries and ordered block by block, so one pass keeps
  // a block of the power spectrum (kBlockBins * kLanes floats = 128 KB) in L2 while every
  // filter's weights for it stream through.
  static constexpr int kBlockBins = 4096;
  struct BlockRun {
    int filter;
    int start;
    int length;
    int weight;
  };
  std::vector<BlockRun> block_runs_;

  SpectrumGeometry geometry_;
  std::vector<FilterSpec> filters_;
  std::array<int, kAllMethods.size()> bank_offset_{}, bank_count_{};  // by the owning method
  std::vector<int> first_run_;  // filter f's runs are [first_run_[f], first_run_[f + 1])
  std::vector<Run> runs_;
  std::vector<float> weights_;
  std::vector<int> polar_bin_;         // per half bin: polarogram bin of (row, kx), -1 for DC
  std::vector<int> polar_mirror_bin_;  // bin of the conjugate partner, -1 when not mirrored
  std::vector<double> window_;
};

// The FilterSet for a size, built on first use and shared (thread-safe cache keyed by size,
// least recently used sizes evicted beyond kMaxCachedSizes).
inline constexpr size_t kMaxCachedSizes = 4;
std::shared_ptr<const FilterSet> GetFilterSet(int rows, int cols);

// Places a centred odd-sized kernel on a rows x cols grid with its centre at (0, 0), wrapping
// circularly (kernels larger than the image fold onto it). CV_64FC1.
cv::Mat WrapKernel(const cv::Mat& kernel, int rows, int cols);

}  // namespace textile::features
