#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "query/eval/curve_analysis.h"
#include "query/eval/distance_matrices.h"
#include "query/eval/labelled_set.h"
#include "query/ranking/fusion_defaults.h"
#include "query/eval/retrieval_metrics.h"

namespace textile::eval {

// One ranking (a stored table or a fused ranking) scored on one set: a row of results.json's
// "retrieval" array.
struct RankingRow {
  std::string set;
  std::string method;  // a features method name, or "fused"
  std::string data;    // albedo | normal | gradient; for fused: "albedo" (plain-image default)
                       // or "photometric" (the photometric default)
  std::string table;   // "gabor/albedo", or the fusion "TABLE:WEIGHT,..."
  double p_at_1 = 0;
  double map = 0;
  double extract_ms = 0;  // CPU ms per sample to extract this ranking's vectors from a surface
  double query_ms = 0;    // CPU ms per query over the set's gallery
  int vector_bytes = 0;   // bytes of the stored vectors one sample needs for this ranking
  std::vector<query::CurvePoint> curve;  // recall-precision / ROC points (with_curves)
};

struct SetEvaluation {
  std::string set;
  int queries = 0, gallery = 0, classes = 0;
  double reconstruct_ms = 0;  // mean CPU ms per photometric sample (0: plain images)
  std::string query_backend;  // how query_ms was measured
  std::vector<RankingRow> rows;  // every stored table (extractor order), then "fused"
  DistanceMatrices matrices;     // with the transformed tables (configuration search)
};

// The name under which Featuriser::groups times a fusion's tables extracted together
// ("fused:" + query::ToString(entries)); ScoreFusion uses that timing when the items carry it,
// else the sum of the tables' own timings.
std::string FusionGroupName(std::span<const query::FusionEntry> entries);

// The fused default for a set's data types (query::DefaultFusion).
std::vector<query::FusionEntry> SetDefaultFusion(const LabelledSet& set);

// Every stored (method, data) table of the set and its default fused ranking: P@1, mAP, the
// CPU costs (extraction from the items' timings, query time of the brute-force scan) and vector
// bytes. Throws std::runtime_error on an empty set.
SetEvaluation EvaluateSet(const LabelledSet& set, int threads, bool with_curves);

// Scores of one fusion on an evaluated set (cost fields filled from the set's tables).
RankingRow ScoreFusion(const LabelledSet& set, const SetEvaluation& evaluation,
                       std::span<const query::FusionEntry> entries, bool with_curve);

// Bytes one sample stores for these tables (a transformed table is the stored table's bytes;
// each stored table counted once).
int VectorBytes(const LabelledSet& set, std::span<const query::FusionEntry> entries);

// The thesis experiment (docs/design.md, "Evaluation"): `textiles` synthetic textiles x `orientations` random
// orientations x `lights` lights (a ring at slant 45 deg, read noise 0.2 %, cast shadows), each
// capture reconstructed (robust photometric stereo, which with 3 lights is least squares, and
// Frankot-Chellappa) and featurised on every data type.
struct ThesisOptions {
  uint64_t seed = 1;
  int textiles = 20;
  int orientations = 4;
  int lights = 3;
  int size = 512;
  int threads = 1;
  int timed_items = 8;
};
// normal_error_deg (optional): the mean angular error of each item's reconstruction.
LabelledSet BuildThesisSet(const ThesisOptions& options, const Featuriser& featuriser,
                           std::vector<double>* normal_error_deg = nullptr);

// Retrieval where it fails: mAP of every stored table and the photometric default against one
// condition of the query captures, the gallery fixed (per class: captures at 0 deg and at a
// random rotation, 4 lights at slant 45, read noise 0.2 %). Sweeps: rotation (0-180 deg), read
// noise, defocus blur, scale, illumination (light slant and level), number of lights. Curves
// are named by table ("fused": the default); breaking point: mAP falls by a tenth of its
// reference value.
struct RetrievalSweepOptions {
  uint64_t seed = 1;
  int size = 128;
  int classes = 20;
  int threads = 1;
  bool quick = false;
};
std::vector<Sweep> RunRetrievalSweeps(const RetrievalSweepOptions& options,
                                      const Featuriser& featuriser);

}  // namespace textile::eval
