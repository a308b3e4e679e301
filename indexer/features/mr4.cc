#include "indexer/features/mr4.h"

#include "indexer/features/mr8.h"

namespace textile::features {

std::vector<double> CollapseMr4(std::span<const double> mr8) {
  return {mr8[0], mr8[1], mr8[2 + kMr4Scale], mr8[2 + kMrScales + kMr4Scale]};
}

std::vector<double> CollapseMr4FromFilters(std::span<const double> mr8_energies) {
  return CollapseMr4(CollapseMr8(mr8_energies));
}

bool Mr4DrawsFilter(int f) {
  const int per_type = kMrScales * kMrOrientations;
  const bool isotropic = f >= 2 * per_type;
  return isotropic || (f % per_type) / kMrOrientations == kMr4Scale;
}

}  // namespace textile::features
