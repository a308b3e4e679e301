#include "indexer/features/feature_proto.h"

#include <stdexcept>

namespace textile::features {
namespace {

void SetAxis(const features::OrientationAxis& axis, proto::OrientationAxis* out) {
  out->set_length(axis.length);
  out->set_stride(axis.stride);
  out->set_degrees_per_bin(axis.degrees_per_bin);
}

features::OrientationAxis AxisFromProto(const proto::OrientationAxis& p) {
  if (p.length() <= 0 || p.stride() <= 0 || !(p.degrees_per_bin() > 0))
    throw std::invalid_argument("orientation axis with length " + std::to_string(p.length()) +
                                ", stride " + std::to_string(p.stride()));
  return {p.length(), p.stride(), p.degrees_per_bin()};
}

}  // namespace

proto::FeatureVector ToProto(const FeatureVector& f, const std::string& sample_id) {
  proto::FeatureVector p;
  p.set_sample_id(sample_id);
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
  return p;
}

FeatureVector FromProto(const proto::FeatureVector& p) {
  FeatureVector f;
  f.id = p.sample_id();
  f.data = features::ParseDataType(p.data());
  f.method = features::ParseMethod(p.method());
  f.values.assign(p.values().begin(), p.values().end());
  if (p.has_axis()) f.axis = AxisFromProto(p.axis());
  int end = 0;
  for (const proto::FeaturePart& q : p.parts()) {
    features::Part part;
    part.method = features::ParseMethod(q.method());
    part.offset = q.offset();
    part.size = q.size();
    if (q.has_axis()) part.axis = AxisFromProto(q.axis());
    if (part.offset != end || part.size <= 0)
      throw std::invalid_argument("feature parts do not tile the vector");
    end += part.size;
    f.parts.push_back(part);
  }
  if (f.parts.empty())  // vectors written before parts were stored: one part
    f.parts.push_back({f.method, 0, int(f.values.size()), f.axis});
  else if (size_t(end) != f.values.size())
    throw std::invalid_argument("feature parts cover " + std::to_string(end) + " of " +
                                std::to_string(f.values.size()) + " values");
  return f;
}

}  // namespace textile::features
