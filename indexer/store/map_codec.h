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

// Packs an 8-bit image as a Map: CV_8UC4 in R, G, B, A order (the store::GpuMaps layout) or
// CV_8UC1 (the mask), row 0 at the top; PNG (lossless, what a renderer decodes straight into a
// texture upload) or raw width*height*channels bytes. Throws std::invalid_argument on other types.
proto::Map EncodeMap(const cv::Mat& image, const std::string& kind, MapEncoding encoding);

// Packs a float image (CV_32FC1..4, row 0 at the top) bit for bit as RAW_FLOAT32; the store's
// column family compresses it (schema.h).
proto::Map EncodeFloatMap(const cv::Mat& image, const std::string& kind);

// Back to a Mat of the Map's own type: CV_8UC4 (RGBA) or CV_8UC1 for 8-bit maps, CV_32FC(channels)
// for RAW_FLOAT32. Throws std::runtime_error naming the kind on a malformed Map (an encoding this
// build does not know, data whose size or decoded shape differs from width x height x channels).
cv::Mat DecodeMap(const proto::Map& map);

}  // namespace textile::store
