#pragma once

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "indexer/store/feature_store.h"
#include "query/eval/distance_matrices.h"
#include "query/eval/labelled_set.h"
#include "query/ranking/catalogue_ranking.h"

namespace textile::eval {

// A fused ranking fitted on a catalogue's own labelled samples (`textile-store learn-fusion`).
//
// The rule is the one the generic defaults were chosen by (GreedySelect: add one unit of weight
// to the table that raises mAP most), scored leave-one-out: every labelled sample is a query
// against all the others. So that the score says how the rule does on samples it was not fitted
// on, it is cross-validated: the samples are split into `folds` class-stratified folds; for each
// fold the rule is fitted on the other folds' samples alone (queries and gallery), and the
// fold's samples are then ranked against the whole catalogue with that fit. The pooled held-out
// rankings give the cross-validated P@1 and mAP; the generic default is scored on the same
// held-out queries. The ranking finally stored is the rule fitted on every sample.
struct FusionLearningOptions {
  int folds = 5;
  int max_units = 8;        // weight units GreedySelect may spend
  double min_gain = 0.002;  // mAP a unit must add
  // Labelled samples used at most (every k-th in id order beyond it): the distance matrices
  // (a double per pair and table) grow with its square, 8 MB per table at 1000, and each fold
  // holds a restricted copy beside them.
  int max_samples = 1000;
  int threads = 1;

  // Throws std::invalid_argument naming the bad field.
  void Check() const;
};

// The catalogue's labelled samples (SampleMeta class_name) with every table of `tables`
// ("method/data" names of stored tables); samples without a class or without one of the
// tables are left out and counted in errors. Throws std::runtime_error when fewer than two
// classes with two samples each remain.
LabelledSet CatalogueSet(const store::FeatureStore& store, const std::vector<std::string>& tables,
                         int max_samples);

struct FusionLearningReport {
  query::CatalogueRanking ranking;
  std::vector<std::string> lines;  // one per fold: its fitted fusion and held-out mAP
};

// Fits and cross-validates on `set` over the tables of `m` named in `pool` (TableName), with
// `generic` scored beside it. `m` must be the all-against-all matrices of `set` (every sample a
// query and in the gallery, each left out of its own ranking).
FusionLearningReport LearnFusion(const LabelledSet& set, const DistanceMatrices& m,
                                 const std::vector<std::string>& pool,
                                 std::span<const query::FusionEntry> generic,
                                 const FusionLearningOptions& options,
                                 const std::function<void(const std::string&)>& log = {});

}  // namespace textile::eval
