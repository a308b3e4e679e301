#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "indexer/core/enum_names.h"
#include "proto/textile.pb.h"

namespace textile::store {

enum class MapEncoding { kPng, kRaw };
inline constexpr auto kMapEncodingNames =
    MakeEnumNames<MapEncoding>("map encoding", {{MapEncoding::kPng, "png"}, {MapEncoding::kRaw, "raw"}});
MapEncoding ParseMapEncoding(const std::string& name);  // kMapEncodingNames; throws

// Packs an RGBA8 image (R, G, B, A order, row 0 at the top; the store::GpuMaps layout) as a Map: PNG
// (lossless, what a renderer decodes straight into a texture upload) or raw width*height*4 bytes.
proto::Map EncodeMap(const cv::Mat& rgba, const std::string& kind, MapEncoding encoding);

// Back to a CV_8UC4 RGBA Mat; throws std::runtime_error on a malformed Map.
cv::Mat DecodeMap(const proto::Map& map);

}  // namespace textile::store
