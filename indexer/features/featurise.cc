#include "indexer/features/featurise.h"

#include "indexer/features/feature_extractor.h"
#include "indexer/features/feature_proto.h"

namespace textile::features {
namespace {

// One extractor per process: its filter sets and FFTW plans are cached per image size.
const FeatureExtractor& Extractor() {
  static const FeatureExtractor extractor;
  return extractor;
}

}  // namespace

// Every method (docs/design.md, "Texture features") on every data type the surface has
// (textile::features, Parseval path).
std::vector<proto::FeatureVector> Featurise(const Surface& surface) {
  std::vector<proto::FeatureVector> out;
  for (const FeatureVector& f : Extractor().Extract(surface))
    out.push_back(ToProto(f, surface.id));
  return out;
}

// Names the extractor configuration; bump when textile::features changes its output.
std::string FeaturiseFingerprint() {
  const auto& o = Extractor().options();
  return "textile-features/1;window=" + std::to_string(static_cast<int>(o.window)) +
         ";albedo_percentile=" + std::to_string(o.histogram.albedo_percentile) +
         ";canonical_normals=" + std::to_string(o.histogram.canonical_normals) +
         ";gradient_max=" + std::to_string(o.histogram.gradient_max);
}

}  // namespace textile::features
