#include "indexer/features/feature_vector.h"

#include <stdexcept>

namespace textile::features {

std::string ToString(DataType data) {
  switch (data) {
    case DataType::kAlbedo:
      return "albedo";
    case DataType::kNormal:
      return "normal";
    case DataType::kGradient:
      return "gradient";
  }
  return "unknown";
}

std::string ToString(Method method) {
  switch (method) {
    case Method::kHistogram:
      return "histogram";
    case Method::kRing:
      return "ring";
    case Method::kWedge:
      return "wedge";
    case Method::kGabor:
      return "gabor";
    case Method::kSchmid:
      return "schmid";
    case Method::kLeungMalik:
      return "leung_malik";
    case Method::kMr8:
      return "mr8";
    case Method::kMr4:
      return "mr4";
    case Method::kPolarogram:
      return "polarogram";
    case Method::kCombined:
      return "combined";
  }
  return "unknown";
}

DataType ParseDataType(std::string_view text) {
  for (DataType d : kAllDataTypes) {
    if (ToString(d) == text) return d;
  }
  throw std::invalid_argument("unknown data type '" + std::string(text) +
                              "' (albedo, normal, gradient)");
}

Method ParseMethod(std::string_view text) {
  for (Method m : kAllMethods) {
    if (ToString(m) == text) return m;
  }
  throw std::invalid_argument("unknown method '" + std::string(text) +
                              "' (histogram, ring, wedge, gabor, schmid, leung_malik, mr8, mr4, "
                              "polarogram, combined)");
}

int NumChannels(DataType data) { return data == DataType::kGradient ? 1 : 3; }

}  // namespace textile::features
