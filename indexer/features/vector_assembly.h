#pragma once

#include <span>
#include <vector>

#include "indexer/core/surface.h"
#include "indexer/features/feature_vector.h"
#include "indexer/features/filter_set.h"
#include "indexer/features/histogram.h"

namespace textile::features {

// Shared by the Parseval path and the reference path: both fill the same per-filter energies
// (energies[f * kLanes + lane], polarogram[bin * kLanes + lane]) and this turns them into vectors,
// so the two paths differ only in how the energies are computed.

// Lane of channel k of a data type: albedo R, G, B -> 0, 1, 2; normal n_l, n_t, n_z -> 3, 4, 5;
// gradient g -> 6.
int Lane(DataType data, int channel);

// A filter output as compared: log(kLogEnergyFloor + O / N), O = sum_xy e^2, N pixels.
float LogEnergy(double o, double num_pixels);

std::vector<FeatureVector> AssembleVectors(const Surface& surface,
                                           std::span<const DataType> data_types,
                                           std::span<const Method> methods, const FilterSet& set,
                                           const double* energies, const double* polarogram,
                                           const HistogramOptions& histogram);

}  // namespace textile::features
