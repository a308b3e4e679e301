#pragma once

#include <string>

#include "indexer/features/feature_vector.h"
#include "proto/textile.pb.h"

namespace textile::features {

// The one conversion between textile::features' FeatureVector and the store's proto (the
// indexer writes with ToProto; the query service reads with FromProto).
proto::FeatureVector ToProto(const FeatureVector& f, const std::string& sample_id);
// Throws std::invalid_argument on an unknown method or data name or a malformed layout.
FeatureVector FromProto(const proto::FeatureVector& p);

}  // namespace textile::features
