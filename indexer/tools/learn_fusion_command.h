#pragma once

#include <string>

#include "query/eval/fusion_learning.h"

namespace textile {

// `textile-store learn-fusion`: fits a fused ranking on the store's labelled samples
// (eval::LearnFusion), prints the folds and the cross-validated scores beside the generic
// default's, and stores it as the catalogue's default ranking (store::kRankingKey) unless its
// cross-validated mAP is below the generic default's (refused: exit 1, the store unchanged) or
// dry_run. reset: removes a stored ranking instead. Returns the exit status.
struct LearnFusionFlags {
  std::string db;
  eval::FusionLearningOptions options;
  bool dry_run = false;
  bool reset = false;
  bool json = false;
};
int LearnFusionCommand(const LearnFusionFlags& flags);

}  // namespace textile
