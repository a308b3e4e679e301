#include "indexer/features/mr4.h"

#include "indexer/features/mr8.h"

namespace textile::features {

std::vector<double> CollapseMr4(std::span<const double> mr8) {
  return {mr8[0], mr8[1], mr8[2 + kMr4Scale], mr8[2 + kMrScales + kMr4Scale]};
}

}  // namespace textile::features
