#pragma once

#include <vector>

#include "indexer/features/feature_vector.h"

namespace textile::features {

// Combined filter banks (thesis §7.6.11): the concatenation of the nine other methods' vectors
// of one data type, in kAllMethods order. Each method's values are scaled to unit L2 norm (a
// zero vector stays zero) so every method weighs the same in the combined distance, whatever its
// units (histogram fractions, RMS responses) and length; the parts keep their own axes (Leung-
// Malik contributes its oriented and isotropic parts), and OffsetInvariantDistance compares each
// part with its own offset rule. raw concatenates the parts' unscaled raw outputs.
FeatureVector Combine(const std::vector<FeatureVector>& methods);

}  // namespace textile::features
