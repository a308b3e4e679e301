#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "indexer/features/feature_vector.h"
#include "query/ranking/distance_transform.h"

namespace textile::query {

// Fused rankings (docs/query.md, "Fused rankings"). A fused distance between a query and a stored sample is
//   D = sum over entries m of w_m * d_m / s_m
// where d_m = features::OffsetInvariantDistance on table m = (method, data, transform) (the
// stored vectors and the query's, both passed through the entry's Transform), s_m the table's
// scale (DistanceScale, computed once from the stored catalogue when the table is loaded) and
// w_m a fixed weight (the same for every query). Entries whose data type a query lacks (an
// albedo-only image against a photometric catalogue) cannot be computed: use the default for the
// data types both sides have (DefaultFusion).

struct FusionEntry {
  features::Method method = features::Method::kGabor;
  features::DataType data = features::DataType::kAlbedo;
  Transform transform = Transform::kNone;
  double weight = 1;
};

// A table's name: "method/data", or "method/data~transform" when transformed
// (e.g. "gabor/albedo", "leung_malik/albedo~centred").
std::string TableName(const FusionEntry& entry);
// "TABLE[:WEIGHT],TABLE[:WEIGHT],..." (weight 1 when left out) -> entries; throws
// std::invalid_argument naming the bad term (unknown method, data or transform, a transform that
// does not apply, a weight that is not a positive number, a repeated table).
std::vector<FusionEntry> ParseFusion(std::string_view text);
// The inverse: "TABLE:WEIGHT,..." (weights as %g).
std::string ToString(std::span<const FusionEntry> entries);

// The default fused ranking for the data types available on both sides of a comparison: with
// normal and gradient data (photometric catalogues) the photometric default, otherwise the
// albedo default (plain images). Chosen by measurement (docs/evaluation.md; textile-fusion-study).
std::span<const FusionEntry> DefaultFusion(std::span<const features::DataType> available);
std::span<const FusionEntry> DefaultAlbedoFusion();
std::span<const FusionEntry> DefaultPhotometricFusion();

// The scale s_m of a table: the median offset-invariant distance over a deterministic sample of
// pairs of distinct vectors (all pairs when there are at most `pairs` of them). The vectors are
// ordered by id first, so the scale does not depend on load order or sharding, but it does
// depend on the whole catalogue: a sharded service computes it over every shard's vectors (or
// on one rank and broadcasts it). Returns 1 for tables of fewer than two vectors, and falls back
// to the mean, then 1, when the median is 0 (duplicate vectors).
inline constexpr int kScalePairs = 2000;
inline constexpr uint64_t kScaleSeed = 0x7e571e5ca1eULL;
// The pairs DistanceScale measures, as positions in the id-sorted table of n vectors: every
// pair (i < j) when n (n - 1) / 2 <= pairs, else `pairs` draws of distinct positions. The query
// service draws the same pairs over the rows of a snapshot (all shards' ids sorted) without
// building FeatureVectors.
std::vector<std::pair<uint64_t, uint64_t>> ScalePairs(uint64_t n, int pairs = kScalePairs,
                                                      uint64_t seed = kScaleSeed);
// The scale from the sampled distances: their median; the mean when the median is 0; 1 when
// that is 0 too or there are none.
double ScaleFromDistances(std::vector<double> distances);
// The sampled distances themselves (what DistanceScale takes the median of), in sample order.
std::vector<double> SampledPairDistances(std::span<const features::FeatureVector* const> table,
                                         int pairs = kScalePairs, uint64_t seed = kScaleSeed);
double DistanceScale(std::span<const features::FeatureVector* const> table,
                     int pairs = kScalePairs, uint64_t seed = kScaleSeed);
double DistanceScale(std::span<const features::FeatureVector> table, int pairs = kScalePairs,
                     uint64_t seed = kScaleSeed);

// sum_m w_m * distances[m] / scales[m] over the entries, in the entries' order. Throws
// std::invalid_argument when the three spans differ in length or a scale is not positive.
double FusedDistance(std::span<const FusionEntry> entries, std::span<const double> distances,
                     std::span<const double> scales);

}  // namespace textile::query
