#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "indexer/core/surface.h"
#include "indexer/store/map_codec.h"
#include "proto/textile.pb.h"

namespace textile::store {

class FeatureStore;

// The maps column family's records of one sample (schema.h, key "id/kind"): the GPU maps a
// renderer uploads, and the float maps and mask from which textile-store export rebuilds the
// files textile-reconstruct writes, bit for bit (p, q and g are not stored: NormalsToGradients
// derives them from the normals and the mask, as Reconstruct does).
inline constexpr std::string_view kAlbedoKind = "albedo";           // RGBA8, albedo_scale
inline constexpr std::string_view kNormalmapKind = "normalmap";     // RGBA8, height scale/offset
inline constexpr std::string_view kMaskKind = "mask";               // 8-bit grey, 255 inside
inline constexpr std::string_view kAlbedoLinearKind = "albedo_linear";  // float32 x 3, linear RGB
inline constexpr std::string_view kNormalKind = "normal";           // float32 x 3, unit
inline constexpr std::string_view kHeightKind = "height";           // float32 x 1, pixels

// The GPU maps every sample has: albedo and normalmap.
std::vector<std::string> GpuMapKinds();
// The kinds a Surface is rebuilt from: mask, albedo_linear and, with geometry, normal and height.
// A sample has all of them or (textile-index --no-float-maps, stores before they were added) none.
std::vector<std::string> SourceMapKinds(bool has_geometry);

// The GpuMapKinds records, the 8-bit ones in `encoding`, and with `float_maps` the SourceMapKinds
// (the mask in `encoding`, the float maps as RAW_FLOAT32). The albedo map carries albedo_scale,
// the normalmap height_scale and height_offset: with the SampleMeta every number of maps.json.
std::vector<proto::Map> EncodeSurfaceMaps(const Surface& surface, MapEncoding encoding,
                                          bool float_maps = true);

// DecodeMap of one of a sample's maps, checked against the sample and its kind: the size of the
// SampleMeta, the Mat type the kind has (albedo, normalmap CV_8UC4; mask CV_8UC1; albedo_linear,
// normal CV_32FC3; height CV_32FC1), positive finite scales on the albedo and the normalmap.
// Throws std::runtime_error naming the kind and what is wrong.
cv::Mat DecodeSampleMap(const proto::SampleMeta& meta, const proto::Map& map);

// The Surface the maps were encoded from, from its SourceMapKinds (id, size and has_geometry from
// the SampleMeta). Throws std::runtime_error naming what is missing or malformed.
Surface DecodeSurface(const proto::SampleMeta& meta, const std::vector<proto::Map>& maps);

// DecodeSurface on a stored sample. Throws StoreError naming the sample when it is absent, or
// when its records lack kinds (a store written before the float maps were stored: re-index).
Surface LoadSurface(const FeatureStore& store, const std::string& id);

}  // namespace textile::store
