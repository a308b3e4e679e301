#include "indexer/features/vector_assembly.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "indexer/features/combined.h"
#include "indexer/features/method_registry.h"

namespace textile::features {
namespace {

constexpr int kLanes = FilterSet::kLanes;

// A filter-bank or polarogram vector from the per-filter energies e and polarogram bins pol:
// per channel the bank's energies (or bins), collapsed by the method, laid out part by part.
FeatureVector SpectralVector(const Surface& surface, const MethodSpec& spec, DataType d,
                             const FilterSet& set, const double* e, const double* pol) {
  FeatureVector fv;
  fv.id = surface.id;
  fv.data = d;
  fv.method = spec.method;
  const int nc = NumChannels(d);
  std::vector<std::vector<double>> outputs(nc);  // per channel
  for (int c = 0; c < nc; ++c) {
    std::vector<double> in;
    if (spec.source == MethodSource::kPolarogram) {
      for (int b = 0; b < kPolarogramBins; ++b) in.push_back(pol[size_t(b) * kLanes + Lane(d, c)]);
    } else {
      const int off = set.Offset(spec.method), count = set.Count(spec.method);
      for (int f = 0; f < count; ++f) in.push_back(e[size_t(off + f) * kLanes + Lane(d, c)]);
    }
    outputs[c] = spec.collapse ? spec.collapse(in) : std::move(in);
    if (int(outputs[c].size()) != spec.outputs_per_channel())  // a registry entry out of step
      throw std::logic_error("method " + std::string(spec.name) + ": " +
                             std::to_string(outputs[c].size()) + " outputs per channel, parts say " +
                             std::to_string(spec.outputs_per_channel()));
  }
  int first = 0;  // of the part within a channel's outputs
  for (int p = 0; p < spec.num_parts; ++p) {
    const PartLayout& part = spec.parts[p];
    fv.parts.push_back({spec.method, int(fv.raw.size()), part.per_channel * nc, part.axis});
    for (int c = 0; c < nc; ++c)
      fv.raw.insert(fv.raw.end(), outputs[c].begin() + first,
                    outputs[c].begin() + first + part.per_channel);
    first += part.per_channel;
  }
  const double n = set.geometry().num_pixels();
  for (double o : fv.raw) fv.values.push_back(LogEnergy(o, n));
  fv.axis = spec.axis();
  return fv;
}

FeatureVector HistogramVector(const Surface& surface, DataType d, const HistogramOptions& options) {
  FeatureVector fv;
  fv.id = surface.id;
  fv.data = d;
  fv.method = Method::kHistogram;
  fv.raw = HistogramCounts(surface, d, options);
  double total = 0;
  for (double c : fv.raw) total += c;
  for (double c : fv.raw) fv.values.push_back(float(c / total));
  fv.parts = {{Method::kHistogram, 0, int(fv.values.size()), std::nullopt}};
  return fv;
}

// A local-pattern vector: per block (radius) sqrt(count / block total); an empty block (no
// centre at that radius: a tiny or mostly masked image) stays zero.
FeatureVector PatternVector(const Surface& surface, const MethodSpec& spec, DataType d) {
  FeatureVector fv;
  fv.id = surface.id;
  fv.data = d;
  fv.method = spec.method;
  fv.raw = spec.pattern(surface, d);
  if (int(fv.raw.size()) != VectorSize(spec.method, NumChannels(d)))  // a registry entry out of step
    throw std::logic_error("method " + std::string(spec.name) + ": " +
                           std::to_string(fv.raw.size()) + " counts, blocks say " +
                           std::to_string(VectorSize(spec.method, NumChannels(d))));
  fv.values.resize(fv.raw.size(), 0.f);
  size_t first = 0;
  for (int block : spec.blocks) {
    double total = 0;
    for (size_t i = first; i < first + block; ++i) total += fv.raw[i];
    if (total > 0)
      for (size_t i = first; i < first + block; ++i) fv.values[i] = float(std::sqrt(fv.raw[i] / total));
    first += block;
  }
  fv.parts = {{spec.method, 0, int(fv.values.size()), std::nullopt}};
  return fv;
}

FeatureVector SingleVector(const Surface& surface, const MethodSpec& spec, DataType d,
                           const FilterSet& set, const double* e, const double* pol,
                           const HistogramOptions& histogram) {
  switch (spec.source) {
    case MethodSource::kHistogram:
      return HistogramVector(surface, d, histogram);
    case MethodSource::kLocalPattern:
      return PatternVector(surface, spec, d);
    default:
      return SpectralVector(surface, spec, d, set, e, pol);
  }
}

}  // namespace

int Lane(DataType data, int channel) {
  switch (data) {
    case DataType::kAlbedo:
      return channel;
    case DataType::kNormal:
      return 3 + channel;
    case DataType::kGradient:
      return 6;
  }
  return 7;
}

float LogEnergy(double o, double num_pixels) {
  return float(std::log(kLogEnergyFloor + std::max(o, 0.0) / num_pixels));
}

std::vector<FeatureVector> AssembleVectors(const Surface& surface,
                                           std::span<const DataType> data_types,
                                           std::span<const Method> methods, const FilterSet& set,
                                           const double* energies, const double* polarogram,
                                           const HistogramOptions& histogram) {
  std::vector<FeatureVector> out;
  const bool want_combined = AnyFrom(methods, MethodSource::kCombined);
  for (DataType d : data_types) {
    std::vector<FeatureVector> singles;  // every wanted method, and those "combined" joins
    std::vector<FeatureVector> parts;    // what "combined" concatenates, in registry order
    for (const MethodSpec& spec : kMethodRegistry) {
      if (spec.source == MethodSource::kCombined) continue;
      const bool wanted = std::find(methods.begin(), methods.end(), spec.method) != methods.end();
      const bool part = want_combined && spec.joins_combined();
      if (!wanted && !part) continue;
      singles.push_back(SingleVector(surface, spec, d, set, energies, polarogram, histogram));
      if (part) parts.push_back(singles.back());
    }
    for (Method m : methods) {
      if (Spec(m).source == MethodSource::kCombined) {
        out.push_back(Combine(parts));
      } else {
        for (const FeatureVector& fv : singles) {
          if (fv.method == m) out.push_back(fv);
        }
      }
    }
  }
  return out;
}

}  // namespace textile::features
