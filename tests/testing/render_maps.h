#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "indexer/core/surface.h"
#include "render/sample_maps.h"

namespace textile::store {
class FeatureStore;
}

namespace textile::testing {

// An exact procedural surface for the render tests (RandomTexture(seed) on size x size), its
// heights (and so its slopes and normals) multiplied by height_gain.
Surface ProceduralSurface(uint32_t seed, int size, double height_gain, const std::string& id);

// Its GPU maps, encoded as the indexer stores them (store::EncodeGpuMaps).
render::SampleMaps MapsOf(const Surface& surface);

// The surface committed to a store the way textile-index commits a sample (its metadata and
// store::EncodeSurfaceMaps, the 8-bit maps PNG or raw).
void CommitSurface(store::FeatureStore& store, const Surface& surface, bool raw_maps = false);

}  // namespace textile::testing
