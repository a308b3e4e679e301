#pragma once

#include <string>
#include <vector>

#include "indexer/core/surface.h"
#include "proto/textile.pb.h"

namespace textile::features {

// The one place the indexer turns a surface into feature vectors (docs/design.md). Every vector
// carries sample_id, data, method and values (and the orientation axis when directional).
std::vector<proto::FeatureVector> Featurise(const Surface& surface);

// Names the feature configuration; part of every content hash, so changing the methods or their
// parameters re-indexes the catalogue.
std::string FeaturiseFingerprint();

}  // namespace textile::features
