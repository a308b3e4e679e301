#pragma once

#include <complex>
#include <span>
#include <vector>

#include "indexer/core/enum_names.h"
#include "indexer/features/feature_vector.h"

namespace textile::features {

// Distances between feature vectors (thesis §7.5: Euclidean; §7.7: rotation invariance by offset).
//
// Offset rule of a part with an orientation axis (n bins of d degrees, stride s, see
// OrientationAxis): the distance is min over m of || a - S_m b || where S_m moves every block of
// b at once (jointly across channels and scales): (S_m b)(block, k, lane) = b(block, (k - m) mod n,
// lane). The best m is a rotation estimate: a query `a` taken from the match `b` turned
// counter-clockwise (x right, y up) by theta has a(k) ~ b(k - theta / d), so
// rotation_deg = m * d, folded into (-P/2, P/2] with P = n * d the axis period: (-90, 90] for the
// 180-deg-periodic wedge, Gabor and Leung-Malik axes, (-180, 180] for the polarogram (whose
// estimate is only meaningful modulo 180 deg, as the power spectrum is point-symmetric).
// Parts without an axis compare with the plain Euclidean distance. A multi-part vector
// (combined, Leung-Malik) minimises each part on its own and adds the squared part distances.

enum class ShiftSearch {
  kScan,  // direct: every shift, O(n^2) per block
  kFft,   // cross-correlation: min = |a|^2 + |b|^2 - 2 max_m IFFT(sum_blocks A conj(B))(m)
  kAuto,  // the scan for short axes (n <= kScanMaxBins: wedge, Gabor, LM), the FFT otherwise
};
inline constexpr int kScanMaxBins = 32;
// "scan", "fft", "auto" (for a query's shift search option).
inline constexpr auto kShiftSearchNames = MakeEnumNames<ShiftSearch>(
    "shift search",
    {{ShiftSearch::kScan, "scan"}, {ShiftSearch::kFft, "fft"}, {ShiftSearch::kAuto, "auto"}});

struct PartMatch {
  double distance = 0;  // of this part
  int shift_bins = 0;   // 0 for parts without an axis
  double rotation_deg = 0;
};

struct DistanceResult {
  double distance = 0;
  // From the vector's leading directional part: the wedge part for "combined" (9 deg bins),
  // otherwise the first part with an axis; 0 when no part has one.
  int shift_bins = 0;
  double rotation_deg = 0;
  std::vector<PartMatch> parts;  // one per part of a
};

double EuclideanDistance(std::span<const float> a, std::span<const float> b);
// Plain Euclidean over the whole vector (no shifts). Throws std::invalid_argument on mismatch.
double EuclideanDistance(const FeatureVector& a, const FeatureVector& b);

// Minimum over circular shifts of one part (a and b are the part's values).
PartMatch MinOverShifts(std::span<const float> a, std::span<const float> b,
                        const OrientationAxis& axis, ShiftSearch search = ShiftSearch::kAuto);

// The offset-invariant distance of two vectors of the same data type and method (a = query,
// b = match). Throws std::invalid_argument on mismatched vectors or layouts.
DistanceResult OffsetInvariantDistance(const FeatureVector& a, const FeatureVector& b,
                                       ShiftSearch search = ShiftSearch::kAuto);
// The same distance on bare values of a vector of `method` laid out as `parts` (the query
// service keeps a table's values in one array; this is the path both calls take).
DistanceResult OffsetInvariantDistance(std::span<const float> a, std::span<const float> b,
                                       std::span<const Part> parts, Method method,
                                       ShiftSearch search = ShiftSearch::kAuto);

// A query prepared for comparing with many vectors of its layout: the DFT of every sequence of
// its FFT-searched axis parts is computed once (half spectra, real-to-complex). The query
// service's search and its brute-force reference compare through one of these, and
// OffsetInvariantDistance prepares `a` and compares once, so every path computes the same
// numbers bit for bit.
class PreparedQuery {
 public:
  PreparedQuery(std::span<const float> a, std::span<const Part> parts, Method method,
                ShiftSearch search = ShiftSearch::kAuto);
  // The offset-invariant distance of the query to b (same length and layout).
  DistanceResult Distance(std::span<const float> b) const;

 private:
  struct PartSpectrum {
    int sequences = 0;
    std::vector<std::complex<double>> bins;  // sequences x (n / 2 + 1)
    double norm_sq = 0;
  };
  std::vector<float> a_;
  std::vector<Part> parts_;
  Method method_;
  std::vector<bool> fft_;                  // per part: searched by FFT
  std::vector<PartSpectrum> spectra_;      // per part (empty unless fft_)
};

// Shift m in bins as a signed rotation in (-P/2, P/2] degrees.
double ShiftToDegrees(int shift_bins, const OrientationAxis& axis);

// Rotation-invariant embedding (docs/design.md, "Exact offset-invariant search"): every axis
// sequence x (one per block and lane) becomes its DFT magnitudes |X_k| / sqrt(n), k = 0..n-1
// (unchanged by circular shifts); parts without an axis are copied. Then
//   || E(a) - E(b) || <= OffsetInvariantDistance(a, b).distance,
// so an ordinary Euclidean index over E prunes exactly. Same length as values.
std::vector<float> InvariantEmbedding(const FeatureVector& v);
// The same into `out` (values.size() floats) for bare values laid out as `parts`, with
// per-thread FFT buffers (the query service embeds a million rows at load).
void InvariantEmbedding(std::span<const float> values, std::span<const Part> parts,
                        std::span<float> out);
double RotationInvariantLowerBound(const FeatureVector& a, const FeatureVector& b);

}  // namespace textile::features
