#include "query/ranking/catalogue_ranking.h"

#include <stdexcept>

#include <nlohmann/json.hpp>

namespace textile::query {

std::string ToJson(const CatalogueRanking& r) {
  const nlohmann::json j = {{"fusion", ToString(r.entries)},
                            {"cv_map", r.cv_map},
                            {"cv_p_at_1", r.cv_p_at_1},
                            {"generic_cv_map", r.generic_cv_map},
                            {"generic_cv_p_at_1", r.generic_cv_p_at_1},
                            {"samples", r.samples},
                            {"classes", r.classes},
                            {"folds", r.folds}};
  return j.dump();
}

CatalogueRanking ParseCatalogueRanking(std::string_view text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) throw std::invalid_argument("catalogue ranking: not a JSON object");
  auto field = [&](const char* name) -> const nlohmann::json& {
    auto it = j.find(name);
    if (it == j.end()) throw std::invalid_argument(std::string("catalogue ranking: no '") + name + "'");
    return *it;
  };
  auto number = [&](const char* name) {
    const nlohmann::json& v = field(name);
    if (!v.is_number()) throw std::invalid_argument(std::string("catalogue ranking: '") + name + "' is not a number");
    return v.get<double>();
  };
  auto count = [&](const char* name) {
    const nlohmann::json& v = field(name);
    if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() > (1 << 30))
      throw std::invalid_argument(std::string("catalogue ranking: '") + name + "' is not a count");
    return int(v.get<int64_t>());
  };
  const nlohmann::json& fusion = field("fusion");
  if (!fusion.is_string()) throw std::invalid_argument("catalogue ranking: 'fusion' is not a string");
  CatalogueRanking r;
  r.entries = ParseFusion(fusion.get<std::string>());
  if (r.entries.empty()) throw std::invalid_argument("catalogue ranking: 'fusion' is empty");
  r.cv_map = number("cv_map");
  r.cv_p_at_1 = number("cv_p_at_1");
  r.generic_cv_map = number("generic_cv_map");
  r.generic_cv_p_at_1 = number("generic_cv_p_at_1");
  r.samples = count("samples");
  r.classes = count("classes");
  r.folds = count("folds");
  return r;
}

}  // namespace textile::query
