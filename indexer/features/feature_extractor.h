#pragma once

#include <span>
#include <vector>

#include "indexer/core/surface.h"
#include "indexer/features/feature_vector.h"
#include "indexer/features/histogram.h"
#include "indexer/features/method_registry.h"

namespace textile::features {

// Spatial window applied before the Fourier transform (see PrepareChannels). Measured on the 78
// rotated Brodatz images (albedo, nearest unrotated texture; rotation within one bin), none vs
// circular: wedge retrieval 75 vs 78, polarogram 66 vs 71, ring 77 vs 78; wedge and combined
// angle 69 vs 75; Gabor and Leung-Malik 78 either way. The circle is also the region that a
// rotated capture has in common with the original.
enum class Window {
  kNone,           // the thesis: the image as it is (periodic seams add axis-aligned energy)
  kCircularTukey,  // default: flat inside half the inscribed circle, cosine taper to its edge
};

struct ExtractorOptions {
  Window window = Window::kCircularTukey;
  HistogramOptions histogram;
};

// Smallest image side the extractor accepts (smaller sizes throw SampleError).
inline constexpr int kMinImageSide = 4;

// Computes the ten methods on the data types of a surface (docs/design.md, "Texture features") by
// Parseval: one forward real-to-complex FFT per channel (7 for a full surface), |F|^2 once, then
// one pass of the precomputed sparse |H|^2 weights of every filter (FilterSet, cached per image
// size) over it.
//
// Precision: the forward FFTs run in double. A float FFT's error floor (~1e-7 of a channel's
// total energy, spread over all frequencies) is larger than 1e-6 of the weak high-frequency
// filter outputs of natural images, whose power falls by 1e4-1e8 from DC; with double FFTs every
// output matches the reference within 1e-6 (measured ~5e-8 on Brodatz at 512 x 512). The
// weights and |F|^2 are float (relative rounding 6e-8 per term) so the Parseval pass is 8-wide
// float SIMD. At 512 x 512 the seven FFTs take ~5 ms of ~35 ms.
//
// Thread-safe: Extract is const and keeps no per-call state in the object; the per-size caches
// (filter sets, FFTW plans) are shared process-wide under mutexes. Construct one and share it
// across threads and samples; the first sample of a new size pays the FFTW_MEASURE planning and
// the filter precomputation (about a second at 512 x 512).
class FeatureExtractor {
 public:
  explicit FeatureExtractor(ExtractorOptions options = {}) : options_(options) {}

  // Every (data type, method) pair the surface has: albedo always; normal and gradient when
  // has_geometry. Order: data type, then kAllMethods. Throws SampleError (naming surface.id) on
  // unusable input (empty or tiny maps, no valid pixel).
  std::vector<FeatureVector> Extract(const Surface& surface) const;
  // A subset; data types the surface lacks are skipped.
  std::vector<FeatureVector> Extract(const Surface& surface, std::span<const DataType> data_types,
                                     std::span<const Method> methods) const;

  // The thesis's path (§7.6.3): per filter FFT -> multiply by H -> inverse FFT -> sum of squares,
  // in double precision on the full complex plane. Slow; the reference for tests and benchmarks.
  std::vector<FeatureVector> ExtractReference(const Surface& surface,
                                              std::span<const DataType> data_types,
                                              std::span<const Method> methods) const;

  // The data types present in a surface.
  static std::vector<DataType> AvailableDataTypes(const Surface& surface);

  const ExtractorOptions& options() const { return options_; }

 private:
  ExtractorOptions options_;
};

}  // namespace textile::features
