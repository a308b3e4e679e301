#pragma once

#include <span>
#include <string>
#include <string_view>

#include "indexer/features/feature_vector.h"

namespace textile::query {

// Distance-side transforms of stored feature values (docs/query.md, "Fused rankings"): applied alike to the
// stored vectors when a table is loaded and to the query's vector, before
// features::OffsetInvariantDistance. The stored bytes never change; a transformed vector keeps
// the layout (parts, axes), so circular shifts, the lower bound and the FFT search apply as is.
enum class Transform {
  kNone,
  // Log-energy methods (all but histogram): the mean of each channel's values in every part is
  // removed. A gain g on a channel (exposure, illumination level, contrast) adds log g to every
  // log energy of that channel, so the centred vector ignores it and keeps the spectrum's shape.
  // Every axis sequence lies inside one channel's range, so shifts commute with the centring.
  kCentred,
  // Histograms: every bin replaced by its square root, so the Euclidean distance becomes
  // sqrt(2) x the Hellinger distance (Bhattacharyya coefficient), which weighs the many small
  // bins more than the plain L2 of bin fractions does.
  kSqrt,
};

// "none", "centred", "sqrt"; Parse throws std::invalid_argument naming the valid ones.
std::string ToString(Transform transform);
Transform ParseTransform(std::string_view text);

// Whether the transform is defined for a method (kNone: always; kCentred: the log-energy
// methods, all but histogram, lbp and clbp; kSqrt: histogram only, as lbp and clbp are stored
// square-rooted already).
bool Applicable(Transform transform, features::Method method);

// The transformed vector; throws std::invalid_argument when not Applicable.
features::FeatureVector Apply(Transform transform, features::FeatureVector vector);
// The same on the values of a vector of (method, data) with these parts, in place (the query
// service transforms table rows as it loads them); `id` names the sample in errors.
void ApplyInPlace(Transform transform, features::Method method, features::DataType data,
                  std::span<const features::Part> parts, std::span<float> values,
                  std::string_view id = {});

}  // namespace textile::query
