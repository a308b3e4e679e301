#include "query/ranking/distance_transform.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "indexer/features/method_registry.h"

namespace textile::query {

using features::Method;

std::string ToString(Transform transform) {
  switch (transform) {
    case Transform::kNone:
      return "none";
    case Transform::kCentred:
      return "centred";
    case Transform::kSqrt:
      return "sqrt";
  }
  return "?";
}

Transform ParseTransform(std::string_view text) {
  for (Transform t : {Transform::kNone, Transform::kCentred, Transform::kSqrt})
    if (text == ToString(t)) return t;
  throw std::invalid_argument("unknown transform '" + std::string(text) +
                              "' (valid: none, centred, sqrt)");
}

bool Applicable(Transform transform, Method method) {
  switch (transform) {
    case Transform::kNone:
      return true;
    case Transform::kCentred:
      return features::Spec(method).log_energy();
    case Transform::kSqrt:
      return method == Method::kHistogram;
  }
  return false;
}

features::FeatureVector Apply(Transform transform, features::FeatureVector v) {
  ApplyInPlace(transform, v.method, v.data, v.parts, v.values, v.id);
  return v;
}

void ApplyInPlace(Transform transform, Method method, features::DataType data,
                  std::span<const features::Part> parts, std::span<float> values,
                  std::string_view id) {
  if (!Applicable(transform, method)) {
    throw std::invalid_argument("transform " + ToString(transform) + " does not apply to " +
                                features::ToString(method));
  }
  if (transform == Transform::kSqrt) {
    for (float& x : values) x = std::sqrt(std::max(x, 0.f));
  } else if (transform == Transform::kCentred) {
    const int channels = features::NumChannels(data);
    for (const features::Part& part : parts) {
      if (part.method == Method::kHistogram) continue;  // the histogram part of "combined"
      if (part.size % channels != 0 || part.offset + part.size > int(values.size())) {
        throw std::invalid_argument("vector of sample '" + std::string(id) + "': part of " +
                                    std::to_string(part.size) + " values is not " +
                                    std::to_string(channels) + " channel blocks");
      }
      const int per = part.size / channels;
      for (int c = 0; c < channels; ++c) {
        float* x = values.data() + part.offset + c * per;
        double mean = 0;
        for (int i = 0; i < per; ++i) mean += x[i];
        mean /= per;
        for (int i = 0; i < per; ++i) x[i] = float(x[i] - mean);
      }
    }
  }
}

}  // namespace textile::query
