#include "indexer/index/featurise.h"

#include "indexer/features/feature_extractor.h"

namespace textile::index {
namespace {

void SetAxis(const features::OrientationAxis& axis, proto::OrientationAxis* out) {
  out->set_length(axis.length);
  out->set_stride(axis.stride);
  out->set_degrees_per_bin(axis.degrees_per_bin);
}

// One extractor per process: its filter sets and FFTW plans are cached per image size.
const features::FeatureExtractor& Extractor() {
  static const features::FeatureExtractor extractor;
  return extractor;
}

}  // namespace

// Every SPEC §3 method on every data type the surface has (textile::features, Parseval path).
std::vector<proto::FeatureVector> Featurise(const Surface& surface) {
  std::vector<proto::FeatureVector> out;
  for (const features::FeatureVector& f : Extractor().Extract(surface)) {
    proto::FeatureVector& p = out.emplace_back();
    p.set_sample_id(surface.id);
    p.set_data(features::ToString(f.data));
    p.set_method(features::ToString(f.method));
    p.mutable_values()->Assign(f.values.begin(), f.values.end());
    if (f.axis) SetAxis(*f.axis, p.mutable_axis());
    for (const features::Part& part : f.parts) {
      proto::FeaturePart* q = p.add_parts();
      q->set_method(features::ToString(part.method));
      q->set_offset(part.offset);
      q->set_size(part.size);
      if (part.axis) SetAxis(*part.axis, q->mutable_axis());
    }
  }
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

}  // namespace textile::index
