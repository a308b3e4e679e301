#pragma once

#include <nlohmann/json.hpp>

#include "indexer/features/feature_vector.h"

namespace textile::features {

// One JSON object per feature vector (the textile-features output line):
//   {"id", "data": "albedo|normal|gradient", "method", "vector": [...],
//    "orientation_axis": {"length", "stride", "degrees_per_bin"} | null,
//    "parts": [{"method", "offset", "size", "orientation_axis"}, ...]}   (multi-part vectors)
// plus "raw": [...] when with_raw. FromJson accepts what ToJson writes (a missing "parts" means
// one part covering the vector with "orientation_axis"); throws nlohmann::json::exception or
// std::invalid_argument on malformed input.
nlohmann::json ToJson(const FeatureVector& v, bool with_raw = false);
FeatureVector FromJson(const nlohmann::json& j);

nlohmann::json AxisToJson(const std::optional<OrientationAxis>& axis);
std::optional<OrientationAxis> AxisFromJson(const nlohmann::json& j);

}  // namespace textile::features
