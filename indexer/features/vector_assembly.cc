#include "indexer/features/vector_assembly.h"

#include <algorithm>
#include <cmath>

#include "indexer/features/combined.h"
#include "indexer/features/gabor.h"
#include "indexer/features/leung_malik.h"
#include "indexer/features/mr4.h"
#include "indexer/features/mr8.h"
#include "indexer/features/polarogram.h"
#include "indexer/features/wedge.h"

namespace textile::features {
namespace {

constexpr int kLanes = FilterSet::kLanes;

std::optional<OrientationAxis> AxisOf(Method m) {
  switch (m) {
    case Method::kWedge:
      return kWedgeAxis;
    case Method::kGabor:
      return kGaborAxis;
    case Method::kPolarogram:
      return kPolarogramAxis;
    default:
      return std::nullopt;
  }
}

FeatureVector BankVector(const Surface& surface, Method m, DataType d, const FilterSet& set,
                         const double* e, const double* pol) {
  FeatureVector fv;
  fv.id = surface.id;
  fv.data = d;
  fv.method = m;
  const int nc = NumChannels(d);
  const int off = set.Offset(m), count = set.Count(m);
  auto energy = [&](int f, int c) { return e[size_t(off + f) * kLanes + Lane(d, c)]; };
  switch (m) {
    case Method::kLeungMalik:
      for (int c = 0; c < nc; ++c)
        for (int f = 0; f < kLmOriented; ++f) fv.raw.push_back(energy(f, c));
      for (int c = 0; c < nc; ++c)
        for (int f = kLmOriented; f < kLmFilters; ++f) fv.raw.push_back(energy(f, c));
      break;
    case Method::kMr8:
    case Method::kMr4:
      for (int c = 0; c < nc; ++c) {
        std::vector<double> filt(kMr8Filters);
        for (int f = 0; f < kMr8Filters; ++f) filt[f] = energy(f, c);
        std::vector<double> out = CollapseMr8(filt);
        if (m == Method::kMr4) out = CollapseMr4(out);
        fv.raw.insert(fv.raw.end(), out.begin(), out.end());
      }
      break;
    case Method::kPolarogram:
      for (int c = 0; c < nc; ++c)
        for (int b = 0; b < kPolarogramBins; ++b)
          fv.raw.push_back(pol[size_t(b) * kLanes + Lane(d, c)]);
      break;
    default:
      for (int c = 0; c < nc; ++c)
        for (int f = 0; f < count; ++f) fv.raw.push_back(energy(f, c));
  }
  const double n = set.geometry().num_pixels();
  for (double o : fv.raw) fv.values.push_back(LogEnergy(o, n));
  const int size = int(fv.values.size());
  if (m == Method::kLeungMalik) {
    fv.parts = {{m, 0, kLmOriented * nc, kLmAxis},
                {m, kLmOriented * nc, kLmIsotropic * nc, std::nullopt}};
  } else {
    fv.parts = {{m, 0, size, AxisOf(m)}};
    fv.axis = AxisOf(m);
  }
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

bool NeedsSpectrum(Method method) { return method != Method::kHistogram; }

std::vector<FeatureVector> AssembleVectors(const Surface& surface,
                                           std::span<const DataType> data_types,
                                           std::span<const Method> methods, const FilterSet& set,
                                           const double* energies, const double* polarogram,
                                           const HistogramOptions& histogram) {
  std::vector<FeatureVector> out;
  const bool want_combined =
      std::find(methods.begin(), methods.end(), Method::kCombined) != methods.end();
  for (DataType d : data_types) {
    std::vector<FeatureVector> singles;
    for (Method m : kAllMethods) {
      if (m == Method::kCombined) continue;
      const bool wanted = std::find(methods.begin(), methods.end(), m) != methods.end();
      if (!wanted && !want_combined) continue;
      singles.push_back(m == Method::kHistogram
                            ? HistogramVector(surface, d, histogram)
                            : BankVector(surface, m, d, set, energies, polarogram));
    }
    for (Method m : methods) {
      if (m == Method::kCombined) {
        out.push_back(Combine(singles));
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
