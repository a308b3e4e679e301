#include "indexer/features/feature_json.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace textile::features {
namespace {

// Numbers exactly as written: nlohmann's get<int>() would turn 20.5 into 20 and 1e10 into
// garbage, so a field must be a JSON integer in int range, or a finite JSON number.
int IntField(const nlohmann::json& j, const char* key) {
  const nlohmann::json& v = j.at(key);
  constexpr int64_t kMin = std::numeric_limits<int>::min(), kMax = std::numeric_limits<int>::max();
  const bool in_range = v.is_number_unsigned() ? v.get<uint64_t>() <= uint64_t(kMax)
                        : v.is_number_integer() && v.get<int64_t>() >= kMin && v.get<int64_t>() <= kMax;
  if (!in_range)
    throw std::invalid_argument(std::string("\"") + key + "\" must be an integer, not " + v.dump());
  return int(v.get<int64_t>());
}

double NumberField(const nlohmann::json& j, const char* key) {
  const nlohmann::json& v = j.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw std::invalid_argument(std::string("\"") + key + "\" must be a number, not " + v.dump());
  return v.get<double>();
}

// An array of finite numbers that fit T: get<std::vector<float>>() alone would take `true` as 1
// and 1e300 as inf.
template <typename T>
std::vector<T> NumberArray(const nlohmann::json& j, const char* key) {
  const nlohmann::json& a = j.at(key);
  if (!a.is_array()) throw std::invalid_argument(std::string("\"") + key + "\" must be an array");
  std::vector<T> out;
  out.reserve(a.size());
  for (const nlohmann::json& v : a) {
    const double d = v.is_number() ? v.get<double>() : NAN;
    if (!(std::abs(d) <= std::numeric_limits<T>::max()))  // NaN (not a number) fails too
      throw std::invalid_argument(std::string("\"") + key + "\" holds " + v.dump() +
                                  ", not a finite number");
    out.push_back(static_cast<T>(d));
  }
  return out;
}

}  // namespace

nlohmann::json AxisToJson(const std::optional<OrientationAxis>& axis) {
  if (!axis) return nullptr;
  return {{"length", axis->length},
          {"stride", axis->stride},
          {"degrees_per_bin", axis->degrees_per_bin}};
}

std::optional<OrientationAxis> AxisFromJson(const nlohmann::json& j) {
  if (j.is_null()) return std::nullopt;
  return OrientationAxis{IntField(j, "length"), IntField(j, "stride"),
                         NumberField(j, "degrees_per_bin")};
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
  v.values = NumberArray<float>(j, "vector");
  v.axis = j.contains("orientation_axis") ? AxisFromJson(j["orientation_axis"]) : std::nullopt;
  if (j.contains("parts")) {
    for (const auto& p : j["parts"]) {
      v.parts.push_back({ParseMethod(p.at("method").get<std::string>()), IntField(p, "offset"),
                         IntField(p, "size"), AxisFromJson(p.at("orientation_axis"))});
    }
  } else {
    v.parts = {{v.method, 0, int(v.values.size()), v.axis}};
  }
  for (const Part& p : v.parts) {
    if (p.offset < 0 || p.size < 0 || size_t(p.offset) + p.size > v.values.size()) {
      throw std::invalid_argument("feature vector part outside the vector");
    }
  }
  if (j.contains("raw")) v.raw = NumberArray<double>(j, "raw");
  return v;
}

}  // namespace textile::features
