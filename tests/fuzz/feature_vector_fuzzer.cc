// A feature vector as stored (proto::FeatureVector, the features column family) and as JSON
// (textile-features output, features::FromJson: throws nlohmann::json::exception or
// std::invalid_argument on malformed input).
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "indexer/features/feature_json.h"
#include "proto/textile.pb.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  textile::proto::FeatureVector stored;
  if (stored.ParseFromArray(data, static_cast<int>(size))) stored.SerializeAsString();
  const auto j = nlohmann::json::parse(textile::fuzz::AsString(data, size), nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    const auto v = textile::features::FromJson(j);
    textile::features::FromJson(textile::features::ToJson(v));  // what it read, it writes back
  } catch (const nlohmann::json::exception&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
