#pragma once

#include <array>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "indexer/core/enum_names.h"
#include "indexer/core/surface.h"
#include "indexer/features/completed_lbp.h"
#include "indexer/features/feature_vector.h"
#include "indexer/features/filter_spec.h"
#include "indexer/features/gabor.h"
#include "indexer/features/histogram.h"
#include "indexer/features/leung_malik.h"
#include "indexer/features/local_binary_pattern.h"
#include "indexer/features/mr4.h"
#include "indexer/features/mr8.h"
#include "indexer/features/polarogram.h"
#include "indexer/features/ring.h"
#include "indexer/features/schmid.h"
#include "indexer/features/wedge.h"

namespace textile::features {

// The feature methods as data: one entry per method, read by the filter set (which banks to
// build), the Parseval and reference extractors (what to compute), the vector assembly (how
// outputs become values and parts), the filter drawings and every name lookup. Adding a method is
// its own file pair (filters, constants, axis) plus one entry here (and its Method value); no
// switch elsewhere names methods.

// Where a method's values come from.
enum class MethodSource {
  kHistogram,   // bin fractions of the map's values (histogram.h), not from the spectrum
  kFilterBank,  // log mean energies log(kLogEnergyFloor + O / N) of filters in the FilterSet
  kPolarogram,  // the same of the power in the polarogram's angular bins (FilterSet::Polarogram)
  kCombined,    // every other method's vector, each scaled to unit norm (combined.h)
  // Histograms of local patterns of one grey channel per data type (local_binary_pattern.h),
  // one block per radius: values sqrt(count / block total), so the Euclidean distance between
  // two vectors is sqrt(2) x the Hellinger distance per block (chi-square-like, and exact for
  // the offset-invariant search, which is Euclidean). No orientation axis: the codes are
  // rotation invariant themselves. Not part of "combined" (the thesis's nine methods).
  kLocalPattern,
};

// A run of a method's per-channel outputs that becomes one Part of its vectors.
struct PartLayout {
  int per_channel = 0;
  std::optional<OrientationAxis> axis;  // nullopt: compared with the plain Euclidean distance
};

struct MethodSpec {
  Method method;
  std::string_view name;  // JSON "method", the store's keys, --methods, drawings' file names
  MethodSource source;
  // kFilterBank: builds the filters the method owns, in FilterSet order; nullptr when it reads
  // another method's bank (MR4 reads MR8's).
  std::vector<FilterSpec> (*filters)() = nullptr;
  // kFilterBank: the method whose filters it reads (itself when it owns them).
  Method bank = Method::kHistogram;
  // Per channel: the bank's filter energies (or the 360 polarogram bins) -> the method's raw
  // outputs; nullptr keeps them as they are.
  std::vector<double> (*collapse)(std::span<const double> energies) = nullptr;
  // A channel's outputs cut into parts. A vector holds part after part, each channel-major
  // ([channel][outputs of the part]); kHistogram and kCombined have their own layouts.
  std::array<PartLayout, 2> parts{};
  int num_parts = 0;
  // Which filters of the bank its figure (FilterBankImage) shows; nullptr: all.
  bool (*drawn)(int filter) = nullptr;
  // kLocalPattern: the counts of a data type (throws SampleError), and the block (radius) sizes
  // they are normalised by, in order.
  std::vector<double> (*pattern)(const Surface& surface, DataType data) = nullptr;
  std::array<int, kLbpRadii.size()> blocks{};
  // Whether "combined" concatenates this method's vector.
  bool in_combined = true;

  constexpr int outputs_per_channel() const {
    int n = 0;
    for (int i = 0; i < num_parts; ++i) n += parts[i].per_channel;
    return n;
  }
  // The vector-level axis: that of a single-part method, else nullopt.
  constexpr std::optional<OrientationAxis> axis() const {
    return num_parts == 1 ? parts[0].axis : std::nullopt;
  }
  constexpr bool from_spectrum() const {
    return source != MethodSource::kHistogram && source != MethodSource::kLocalPattern;
  }
  // Values are log energies (filter banks, polarogram, combined), not bin fractions.
  constexpr bool log_energy() const { return from_spectrum(); }
  constexpr bool joins_combined() const { return in_combined && source != MethodSource::kCombined; }
  constexpr bool owns_filters() const { return filters != nullptr; }
};

// In Method order (checked below); this order is kAllMethods, the order of vectors in every
// output, and the order of the parts of "combined".
inline constexpr std::array<MethodSpec, 12> kMethodRegistry = {{
    {.method = Method::kHistogram, .name = "histogram", .source = MethodSource::kHistogram},
    {.method = Method::kRing,
     .name = "ring",
     .source = MethodSource::kFilterBank,
     .filters = RingFilters,
     .bank = Method::kRing,
     .parts = {{{kRingFilters, std::nullopt}}},
     .num_parts = 1},
    {.method = Method::kWedge,
     .name = "wedge",
     .source = MethodSource::kFilterBank,
     .filters = WedgeFilters,
     .bank = Method::kWedge,
     .parts = {{{kWedgeFilters, kWedgeAxis}}},
     .num_parts = 1},
    {.method = Method::kGabor,
     .name = "gabor",
     .source = MethodSource::kFilterBank,
     .filters = GaborFilters,
     .bank = Method::kGabor,
     .parts = {{{kGaborBands * kGaborOrientations, kGaborAxis}}},
     .num_parts = 1},
    {.method = Method::kSchmid,
     .name = "schmid",
     .source = MethodSource::kFilterBank,
     .filters = SchmidFilters,
     .bank = Method::kSchmid,
     .parts = {{{kSchmidFilters, std::nullopt}}},
     .num_parts = 1},
    {.method = Method::kLeungMalik,
     .name = "leung_malik",
     .source = MethodSource::kFilterBank,
     .filters = LeungMalikFilters,
     .bank = Method::kLeungMalik,
     .parts = {{{kLmOriented, kLmAxis}, {kLmIsotropic, std::nullopt}}},
     .num_parts = 2},
    {.method = Method::kMr8,
     .name = "mr8",
     .source = MethodSource::kFilterBank,
     .filters = Mr8Filters,
     .bank = Method::kMr8,
     .collapse = CollapseMr8,
     .parts = {{{kMr8Outputs, std::nullopt}}},
     .num_parts = 1},
    {.method = Method::kMr4,
     .name = "mr4",
     .source = MethodSource::kFilterBank,
     .bank = Method::kMr8,
     .collapse = CollapseMr4FromFilters,
     .parts = {{{kMr4Outputs, std::nullopt}}},
     .num_parts = 1,
     .drawn = Mr4DrawsFilter},
    {.method = Method::kPolarogram,
     .name = "polarogram",
     .source = MethodSource::kPolarogram,
     .parts = {{{kPolarogramBins, kPolarogramAxis}}},
     .num_parts = 1},
    {.method = Method::kCombined, .name = "combined", .source = MethodSource::kCombined},
    {.method = Method::kLbp,
     .name = "lbp",
     .source = MethodSource::kLocalPattern,
     .pattern = LbpCounts,
     .blocks = {Riu2Bins(8), Riu2Bins(16), Riu2Bins(24)},
     .in_combined = false},
    {.method = Method::kClbp,
     .name = "clbp",
     .source = MethodSource::kLocalPattern,
     .pattern = ClbpCounts,
     .blocks = {ClbpBins(8), ClbpBins(16), ClbpBins(24)},
     .in_combined = false},
}};

constexpr bool RegistryFollowsMethodOrder() {
  for (size_t i = 0; i < kMethodRegistry.size(); ++i)
    if (static_cast<size_t>(kMethodRegistry[i].method) != i) return false;
  return true;
}
static_assert(RegistryFollowsMethodOrder(), "kMethodRegistry must list methods in Method order");

constexpr const MethodSpec& Spec(Method method) {
  return kMethodRegistry[static_cast<size_t>(method)];
}

// True when one of `methods` takes its values from `source`.
constexpr bool AnyFrom(std::span<const Method> methods, MethodSource source) {
  for (Method m : methods)
    if (Spec(m).source == source) return true;
  return false;
}

// The methods' names (for parsing, printing, CLI checks and the query service's listings) and
// every method in registry order.
inline constexpr auto kMethodNames = [] {
  std::array<EnumName<Method>, kMethodRegistry.size()> names{};
  for (size_t i = 0; i < names.size(); ++i)
    names[i] = {kMethodRegistry[i].method, kMethodRegistry[i].name};
  return EnumNames<Method, kMethodRegistry.size()>("feature method", names);
}();
inline constexpr std::array<Method, kMethodRegistry.size()> kAllMethods = kMethodNames.Values();

// Values of a (data type, method) vector with `channels` channels: what the extractor writes.
constexpr int VectorSize(Method method, int channels) {
  const MethodSpec& spec = Spec(method);
  if (spec.source == MethodSource::kHistogram) return kHistogramBins;
  if (spec.source == MethodSource::kLocalPattern) {
    int n = 0;
    for (int b : spec.blocks) n += b;
    return n;
  }
  if (spec.source != MethodSource::kCombined) return spec.outputs_per_channel() * channels;
  int n = 0;
  for (const MethodSpec& part : kMethodRegistry)
    if (part.joins_combined()) n += VectorSize(part.method, channels);
  return n;
}
static_assert(VectorSize(Method::kLbp, 3) == kLbpBins && VectorSize(Method::kClbp, 3) == kClbpBins,
              "local-pattern blocks and their counts disagree");

}  // namespace textile::features
