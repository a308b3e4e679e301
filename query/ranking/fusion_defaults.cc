#include "query/ranking/fusion_defaults.h"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>
#include <stdexcept>
#include <optional>
#include <string>

#include "indexer/core/parse_number.h"
#include "indexer/features/distance.h"

namespace textile::query {
namespace {

using features::DataType;
using features::Method;

// Chosen with textile-fusion-study (docs/evaluation.md, "Fused rankings") by one rule: greedy forward selection
// (add one unit of weight to the table that raises mAP most; at most 4 units, stop below a
// 0.002 gain) over the stored tables and their transforms, leaving out the two FFT-path methods
// (polarogram, combined: ~15 us per comparison against ~1 us, and combined is itself a fixed
// fusion of the others). Each on one set, checked on the others.
//
// Plain images: the completed LBP beside the rule's first three units on rotated Brodatz (Gabor,
// the colour histogram's square roots, Leung-Malik centred), its weight chosen on one set and
// scored on the other (textile-fusion-study, docs/evaluation.md, "Fused rankings"): chosen on
// rotated Brodatz (weights 1, 2, 3, 4, 6) it is 2 (mAP 0.965), which scores 0.533 on KTH-TIPS; chosen
// on KTH-TIPS it is 2 as well (0.533 there, 0.965 on Brodatz), so the worst case across the two
// is also the per-set best. Brodatz P@1 0.998 / mAP 0.965, KTH-TIPS 0.996 / 0.533, against the
// three tables alone 0.993 / 0.909 and 0.984 / 0.515; clbp alone 0.989 / 0.909 and 0.984 / 0.476;
// 3632 bytes per sample. Gabor comes first: the ranking's rotation is its best offset (the one
// directional table).
constexpr FusionEntry kAlbedo[] = {
    {Method::kGabor, DataType::kAlbedo, Transform::kNone, 1.0},
    {Method::kClbp, DataType::kAlbedo, Transform::kNone, 2.0},
    {Method::kHistogram, DataType::kAlbedo, Transform::kSqrt, 1.0},
    {Method::kLeungMalik, DataType::kAlbedo, Transform::kCentred, 1.0},
};
// Photometric captures: chosen on a synthetic catalogue whose textiles are captured under two
// conditions (4 lights at slant 50, noise 0.002 / 3 lights at slant 35, noise 0.01, specular
// 0.15), the only synthetic set on which single tables do not all reach mAP 1; checked on the
// same construction with other textiles, a noise-only pair and the thesis-like catalogues. The
// plain-image default loses there (mAP 0.80-0.83 against 0.95-0.98): its Gabor, ring and
// centred tables follow the noise floor of the high-frequency bands, MR8, MR4 and Schmid do not.
constexpr FusionEntry kPhotometric[] = {
    {Method::kMr8, DataType::kAlbedo, Transform::kNone, 1.0},
    {Method::kSchmid, DataType::kAlbedo, Transform::kCentred, 1.0},
    {Method::kMr4, DataType::kAlbedo, Transform::kNone, 1.0},
    {Method::kSchmid, DataType::kNormal, Transform::kCentred, 1.0},
};

double Median(std::vector<double> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) m = (m + *std::max_element(v.begin(), v.begin() + mid)) / 2;
  return m;
}

}  // namespace

std::string TableName(const FusionEntry& e) {
  std::string name = features::ToString(e.method) + "/" + features::ToString(e.data);
  if (e.transform != Transform::kNone) {
    name += '~';
    name += ToString(e.transform);
  }
  return name;
}

std::vector<FusionEntry> ParseFusion(std::string_view text) {
  std::vector<FusionEntry> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    const std::string term(text.substr(start, comma - start));
    start = comma + 1;
    const auto bad = [&](const std::string& why) {
      return std::invalid_argument("fusion term '" + term + "': " + why);
    };
    FusionEntry e;
    std::string table = term;
    if (const size_t colon = term.rfind(':'); colon != std::string::npos) {
      table = term.substr(0, colon);
      const std::string w = term.substr(colon + 1);
      const std::optional<double> weight = ParseFiniteDouble(w);
      if (!weight || *weight <= 0) throw bad("weight '" + w + "' is not a positive number");
      e.weight = *weight;
    }
    const size_t slash = table.find('/');
    if (slash == std::string::npos) throw bad("expected METHOD/DATA[~TRANSFORM][:WEIGHT]");
    const size_t tilde = table.find('~', slash);
    try {
      e.method = features::ParseMethod(table.substr(0, slash));
      e.data = features::ParseDataType(table.substr(slash + 1, tilde - slash - 1));
      if (tilde != std::string::npos) e.transform = ParseTransform(table.substr(tilde + 1));
    } catch (const std::invalid_argument& error) {
      throw bad(error.what());
    }
    if (!Applicable(e.transform, e.method))
      throw bad(ToString(e.transform) + " does not apply to " + features::ToString(e.method));
    for (const FusionEntry& other : out)
      if (TableName(other) == TableName(e)) throw bad("table repeated");
    out.push_back(e);
  }
  return out;
}

std::string ToString(std::span<const FusionEntry> entries) {
  std::string out;
  for (const FusionEntry& e : entries) {
    char weight[32];
    std::snprintf(weight, sizeof weight, "%g", e.weight);
    if (!out.empty()) out += ',';
    out += TableName(e);
    out += ':';
    out += weight;
  }
  return out;
}

std::span<const FusionEntry> DefaultAlbedoFusion() { return kAlbedo; }
std::span<const FusionEntry> DefaultPhotometricFusion() { return kPhotometric; }

std::span<const FusionEntry> DefaultFusion(std::span<const DataType> available) {
  const auto has = [&](DataType d) {
    return std::find(available.begin(), available.end(), d) != available.end();
  };
  if (has(DataType::kNormal) && has(DataType::kGradient)) return DefaultPhotometricFusion();
  return DefaultAlbedoFusion();
}

std::vector<std::pair<uint64_t, uint64_t>> ScalePairs(uint64_t n, int pairs, uint64_t seed) {
  std::vector<std::pair<uint64_t, uint64_t>> out;
  if (n < 2) return out;
  if (n * (n - 1) / 2 <= uint64_t(pairs)) {
    for (uint64_t i = 0; i < n; ++i)
      for (uint64_t j = i + 1; j < n; ++j) out.emplace_back(i, j);
    return out;
  }
  // mt19937_64's sequence is fixed by the standard; the modulo keeps the draw portable too
  // (std::uniform_int_distribution is not specified bit for bit).
  std::mt19937_64 rng(seed);
  out.reserve(pairs);
  for (int k = 0; k < pairs; ++k) {
    const uint64_t a = rng() % n;
    uint64_t b = rng() % (n - 1);
    if (b >= a) ++b;
    out.emplace_back(a, b);
  }
  return out;
}

double ScaleFromDistances(std::vector<double> d) {
  if (d.empty()) return 1;
  const double mean = std::accumulate(d.begin(), d.end(), 0.0) / d.size();
  const double median = Median(std::move(d));
  if (median > 0) return median;
  return mean > 0 ? mean : 1;
}

std::vector<double> SampledPairDistances(std::span<const features::FeatureVector* const> table,
                                         int pairs, uint64_t seed) {
  std::vector<const features::FeatureVector*> sorted(table.begin(), table.end());
  std::sort(sorted.begin(), sorted.end(),
            [](const auto* a, const auto* b) { return a->id < b->id; });
  std::vector<double> out;
  for (const auto& [a, b] : ScalePairs(sorted.size(), pairs, seed))
    out.push_back(features::OffsetInvariantDistance(*sorted[a], *sorted[b]).distance);
  return out;
}

double DistanceScale(std::span<const features::FeatureVector* const> table, int pairs,
                     uint64_t seed) {
  return ScaleFromDistances(SampledPairDistances(table, pairs, seed));
}

double DistanceScale(std::span<const features::FeatureVector> table, int pairs, uint64_t seed) {
  std::vector<const features::FeatureVector*> ptrs;
  ptrs.reserve(table.size());
  for (const auto& v : table) ptrs.push_back(&v);
  return DistanceScale(ptrs, pairs, seed);
}

double FusedDistance(std::span<const FusionEntry> entries, std::span<const double> distances,
                     std::span<const double> scales) {
  if (entries.size() != distances.size() || entries.size() != scales.size()) {
    throw std::invalid_argument("fused distance: " + std::to_string(entries.size()) +
                                " entries, " + std::to_string(distances.size()) + " distances, " +
                                std::to_string(scales.size()) + " scales");
  }
  double sum = 0;
  for (size_t m = 0; m < entries.size(); ++m) {
    if (!(scales[m] > 0)) {
      throw std::invalid_argument("fused distance: scale of " +
                                  features::ToString(entries[m].method) + "/" +
                                  features::ToString(entries[m].data) + " is not positive");
    }
    sum += entries[m].weight * distances[m] / scales[m];
  }
  return sum;
}

}  // namespace textile::query
