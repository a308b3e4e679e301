#include "tests/testing/feature_catalogue.h"

#include <chrono>
#include <cstdio>

#include "indexer/features/feature_extractor.h"
#include "indexer/features/feature_proto.h"
#include "tests/testing/procedural_texture.h"

namespace textile::testing {

std::vector<FeatureSample> ProceduralFeatureCatalogue(int textures,
                                                      const std::vector<double>& rotations_deg,
                                                      int size, uint32_t seed) {
  static const features::FeatureExtractor extractor;
  std::vector<FeatureSample> out;
  for (int t = 0; t < textures; ++t) {
    const ProceduralTexture texture = RandomTexture(seed * 1000 + t);
    char class_name[24];
    std::snprintf(class_name, sizeof(class_name), "c%03d", t);
    for (size_t r = 0; r < rotations_deg.size(); ++r) {
      char id[48];
      std::snprintf(id, sizeof(id), "t%03d_r%zu", t, r);
      const Surface surface = RenderTexture(texture, size, size, rotations_deg[r], id);
      out.push_back({id, class_name, extractor.Extract(surface)});
    }
  }
  return out;
}

void CommitSamples(store::FeatureStore& store, const std::vector<FeatureSample>& samples,
                   const std::string& job_id) {
  const int64_t now = std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  for (const FeatureSample& sample : samples) {
    store::SampleRecords records;
    records.meta.set_id(sample.id);
    records.meta.set_class_name(sample.class_name);
    records.meta.set_content_hash("test:" + sample.id + ":" + std::to_string(now));
    records.meta.set_indexed_unix_ms(now);
    records.meta.set_job_id(job_id);
    records.meta.set_has_geometry(true);
    for (const auto& v : sample.vectors) records.features.push_back(features::ToProto(v, sample.id));
    store.Commit(std::move(records));
  }
}

}  // namespace textile::testing
