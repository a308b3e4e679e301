#include "indexer/features/feature_vector.h"

#include "indexer/features/method_registry.h"

namespace textile::features {

std::string ToString(Method method) { return std::string(kMethodNames.Name(method)); }

Method ParseMethod(std::string_view text) { return kMethodNames.Parse(text); }

int NumChannels(DataType data) { return data == DataType::kGradient ? 1 : 3; }

}  // namespace textile::features
