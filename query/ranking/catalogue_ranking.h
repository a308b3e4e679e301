#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "query/ranking/fusion_defaults.h"

namespace textile::query {

// A catalogue's own default ranking: the fusion `textile-store learn-fusion` fitted on the
// catalogue's labelled samples, with the cross-validated scores it was accepted on. Stored as
// JSON under store::kRankingKey; the query service ranks default searches with it when the query
// has every table it names, and with the generic default (DefaultFusion) otherwise.
struct CatalogueRanking {
  std::vector<FusionEntry> entries;
  // Cross-validated mean average precision and P@1 of the fitted rule, and of the generic default
  // on the same folds (the learned one is stored only when it is not below the generic one).
  double cv_map = 0;
  double cv_p_at_1 = 0;
  double generic_cv_map = 0;
  double generic_cv_p_at_1 = 0;
  int samples = 0;  // labelled samples it was fitted on
  int classes = 0;
  int folds = 0;
};

// {"fusion": "TABLE:WEIGHT,...", "cv_map": ..., ...}; Parse throws std::invalid_argument naming
// the bad field.
std::string ToJson(const CatalogueRanking& ranking);
CatalogueRanking ParseCatalogueRanking(std::string_view json);

}  // namespace textile::query
