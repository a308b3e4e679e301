#include "indexer/features/feature_json.h"

#include <stdexcept>

namespace textile::features {

nlohmann::json AxisToJson(const std::optional<OrientationAxis>& axis) {
  if (!axis) return nullptr;
  return {{"length", axis->length},
          {"stride", axis->stride},
          {"degrees_per_bin", axis->degrees_per_bin}};
}

std::optional<OrientationAxis> AxisFromJson(const nlohmann::json& j) {
  if (j.is_null()) return std::nullopt;
  return OrientationAxis{j.at("length").get<int>(), j.at("stride").get<int>(),
                         j.at("degrees_per_bin").get<double>()};
}

nlohmann::json ToJson(const FeatureVector& v, bool with_raw) {
  nlohmann::json j;
  j["id"] = v.id;
  j["data"] = ToString(v.data);
  j["method"] = ToString(v.method);
  j["vector"] = v.values;
  j["orientation_axis"] = AxisToJson(v.axis);
  if (v.parts.size() > 1) {
    nlohmann::json parts = nlohmann::json::array();
    for (const Part& p : v.parts) {
      parts.push_back({{"method", ToString(p.method)},
                       {"offset", p.offset},
                       {"size", p.size},
                       {"orientation_axis", AxisToJson(p.axis)}});
    }
    j["parts"] = parts;
  }
  if (with_raw) j["raw"] = v.raw;
  return j;
}

FeatureVector FromJson(const nlohmann::json& j) {
  FeatureVector v;
  v.id = j.at("id").get<std::string>();
  v.data = ParseDataType(j.at("data").get<std::string>());
  v.method = ParseMethod(j.at("method").get<std::string>());
  v.values = j.at("vector").get<std::vector<float>>();
  v.axis = j.contains("orientation_axis") ? AxisFromJson(j["orientation_axis"]) : std::nullopt;
  if (j.contains("parts")) {
    for (const auto& p : j["parts"]) {
      v.parts.push_back({ParseMethod(p.at("method").get<std::string>()), p.at("offset").get<int>(),
                         p.at("size").get<int>(), AxisFromJson(p.at("orientation_axis"))});
    }
  } else {
    v.parts = {{v.method, 0, int(v.values.size()), v.axis}};
  }
  for (const Part& p : v.parts) {
    if (p.offset < 0 || p.size < 0 || size_t(p.offset) + p.size > v.values.size()) {
      throw std::invalid_argument("feature vector part outside the vector");
    }
  }
  if (j.contains("raw")) v.raw = j["raw"].get<std::vector<double>>();
  return v;
}

}  // namespace textile::features
