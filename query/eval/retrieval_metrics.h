#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace textile::query {

// Ranking metrics from ranked lists with class labels (docs/evaluation.md, "Retrieval metrics"; thesis §2.4.2, §7.8).
//
// A query's relevant set is every OTHER gallery item of the query's class (the query itself is
// left out of its own ranking when it is in the gallery). A ranking is judged into a list of
// flags in rank order; the metrics are:
//   P@1  = 1 if the item at rank 1 is relevant, else 0;
//   AP   = (1 / R) * sum over ranks k = 1..N with a relevant item of P(k), P(k) = (relevant items
//          in the top k) / k, over the FULL ranking of the N candidates (R = size of the relevant
//          set; relevant items missing from a truncated list add 0);
//   mAP  = mean AP over the queries with R > 0 (queries without a relevant item are counted in
//          `queries` but in neither mean); P@1 is averaged over the same queries.
// Curves pool the counts of every query at each cutoff k = 1..N (a query with fewer candidates
// keeps its whole list): precision = tp / (tp + fp), recall = tp / (tp + fn),
// fallout = fp / (fp + tn), accuracy = (tp + tn) / (tp + fp + fn + tn), the sums over queries.
// Ties in distance are broken by gallery index (RankByDistance), so results are deterministic.

struct JudgedRanking {
  std::vector<bool> relevant;  // rank order, relevant[0] is rank 1
  int num_relevant = 0;        // R: relevant items among all candidates (>= those listed)
  int num_candidates = 0;      // N: candidates ranked (the gallery less the query), >= listed
};

// Judges a ranked list of class labels against the query's class. num_relevant and
// num_candidates default (-1) to the counts in the list, i.e. a full ranking.
JudgedRanking Judge(std::string_view query_class, std::span<const std::string> ranked_classes,
                    int num_relevant = -1, int num_candidates = -1);
// Same from integer class labels.
JudgedRanking Judge(int query_class, std::span<const int> ranked_classes, int num_relevant = -1,
                    int num_candidates = -1);

double PrecisionAt1(const JudgedRanking& ranking);
// NaN when num_relevant is 0.
double AveragePrecision(const JudgedRanking& ranking);

struct RetrievalScores {
  int queries = 0;         // all
  int scored_queries = 0;  // with R > 0
  double p_at_1 = 0;
  double map = 0;
};
RetrievalScores Score(std::span<const JudgedRanking> rankings);

struct CurvePoint {
  int cutoff = 0;  // k
  double precision = 0;
  double recall = 0;
  double fallout = 0;
  double accuracy = 0;
};
// One point per cutoff k = 1..max N: the recall-precision curve is (recall, precision), the ROC
// curve (fallout, recall). Throws std::invalid_argument on a ranking whose counts are
// inconsistent (more flags than candidates, or more relevant flags than num_relevant).
std::vector<CurvePoint> CutoffCurve(std::span<const JudgedRanking> rankings);

// Gallery indices in ascending distance, ties by index; `exclude` (the query's own index, or -1)
// is left out.
std::vector<int> RankByDistance(std::span<const double> distances, int exclude = -1);

}  // namespace textile::query
