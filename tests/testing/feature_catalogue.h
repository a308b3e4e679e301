#pragma once

#include <string>
#include <vector>

#include "indexer/features/feature_vector.h"
#include "indexer/store/feature_store.h"

namespace textile::testing {

// A sample with every feature vector of textile::features (real features of exact procedural
// textures: RandomTexture rendered at several rotations), for query tests.
struct FeatureSample {
  std::string id;
  std::string class_name;
  std::vector<features::FeatureVector> vectors;  // every (data, method) of a full surface
};

// `textures` textures (classes "c000"...), each rendered size x size at every rotation;
// ids "t000_r0", "t000_r1", ... (texture, rotation index).
std::vector<FeatureSample> ProceduralFeatureCatalogue(int textures,
                                                      const std::vector<double>& rotations_deg,
                                                      int size = 48, uint32_t seed = 1);

// Commits each sample as textile-index would (SampleMeta with class and a content hash, every
// vector through features::ToProto), one WriteBatch per sample.
void CommitSamples(store::FeatureStore& store, const std::vector<FeatureSample>& samples,
                   const std::string& job_id = "test-job");

}  // namespace textile::testing
