#include "query/eval/retrieval_metrics.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace textile::query {
namespace {

JudgedRanking Flags(std::vector<bool> relevant, int num_relevant, int num_candidates) {
  return {std::move(relevant), num_relevant, num_candidates};
}

TEST(RetrievalMetrics, JudgeMarksTheQueryClass) {
  const std::vector<std::string> ranked = {"wool", "silk", "wool", "linen"};
  const JudgedRanking r = Judge("wool", ranked);
  EXPECT_EQ(r.relevant, (std::vector<bool>{true, false, true, false}));
  EXPECT_EQ(r.num_relevant, 2);
  EXPECT_EQ(r.num_candidates, 4);
  const std::vector<int> labels = {3, 3, 1};
  const JudgedRanking t = Judge(1, labels, 2, 10);  // truncated: one relevant not listed
  EXPECT_EQ(t.relevant, (std::vector<bool>{false, false, true}));
  EXPECT_EQ(t.num_relevant, 2);
  EXPECT_EQ(t.num_candidates, 10);
  EXPECT_THROW(Judge("wool", ranked, 1), std::invalid_argument);     // 2 listed, R = 1
  EXPECT_THROW(Judge("wool", ranked, 2, 3), std::invalid_argument);  // 4 listed, N = 3
}

// AP = (1/R) sum over relevant ranks k of P(k).
TEST(RetrievalMetrics, AveragePrecisionByHand) {
  // Relevant at ranks 1 and 3 of 5: (1/1 + 2/3) / 2.
  EXPECT_NEAR(AveragePrecision(Flags({1, 0, 1, 0, 0}, 2, 5)), (1.0 + 2.0 / 3) / 2, 1e-12);
  // Relevant at ranks 2 and 5: (1/2 + 2/5) / 2 = 0.45.
  EXPECT_NEAR(AveragePrecision(Flags({0, 1, 0, 0, 1}, 2, 5)), 0.45, 1e-12);
  // Truncated list: ranks 2 and 3 listed, a third relevant item not retrieved adds 0.
  EXPECT_NEAR(AveragePrecision(Flags({0, 1, 1}, 3, 5)), (0.5 + 2.0 / 3) / 3, 1e-12);
  EXPECT_DOUBLE_EQ(AveragePrecision(Flags({1, 1, 0}, 2, 3)), 1.0);
  EXPECT_TRUE(std::isnan(AveragePrecision(Flags({0, 0}, 0, 2))));
  EXPECT_THROW(AveragePrecision(Flags({1, 1}, 1, 2)), std::invalid_argument);
}

TEST(RetrievalMetrics, ScoreAveragesQueriesWithRelevantItems) {
  const std::vector<JudgedRanking> rankings = {Flags({1, 0, 1, 0, 0}, 2, 5),
                                               Flags({0, 1, 0, 0, 1}, 2, 5),
                                               Flags({0, 0, 0}, 0, 3)};  // no relevant item
  const RetrievalScores s = Score(rankings);
  EXPECT_EQ(s.queries, 3);
  EXPECT_EQ(s.scored_queries, 2);
  EXPECT_DOUBLE_EQ(s.p_at_1, 0.5);
  EXPECT_NEAR(s.map, ((1.0 + 2.0 / 3) / 2 + 0.45) / 2, 1e-12);
}

// Pooled counts of two queries with 2 relevant of 5 candidates each (4 relevant, 6 not):
//   k   tp  fp  precision  recall  fallout  accuracy (tp + tn) / 10
//   1   1   1   1/2        1/4     1/6      (1 + 5) / 10
//   2   2   2   1/2        2/4     2/6      (2 + 4) / 10
//   3   3   3   1/2        3/4     3/6      (3 + 3) / 10
//   4   3   5   3/8        3/4     5/6      (3 + 1) / 10
//   5   4   6   4/10       1       1        (4 + 0) / 10
TEST(RetrievalMetrics, CutoffCurveByHand) {
  const std::vector<JudgedRanking> rankings = {Flags({1, 0, 1, 0, 0}, 2, 5),
                                               Flags({0, 1, 0, 0, 1}, 2, 5)};
  const std::vector<CurvePoint> c = CutoffCurve(rankings);
  ASSERT_EQ(c.size(), 5u);
  const double expected[5][4] = {{1.0 / 2, 1.0 / 4, 1.0 / 6, 0.6},
                                 {1.0 / 2, 2.0 / 4, 2.0 / 6, 0.6},
                                 {1.0 / 2, 3.0 / 4, 3.0 / 6, 0.6},
                                 {3.0 / 8, 3.0 / 4, 5.0 / 6, 0.4},
                                 {4.0 / 10, 1.0, 1.0, 0.4}};
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(c[k].cutoff, k + 1);
    EXPECT_NEAR(c[k].precision, expected[k][0], 1e-12) << "k " << k + 1;
    EXPECT_NEAR(c[k].recall, expected[k][1], 1e-12) << "k " << k + 1;
    EXPECT_NEAR(c[k].fallout, expected[k][2], 1e-12) << "k " << k + 1;
    EXPECT_NEAR(c[k].accuracy, expected[k][3], 1e-12) << "k " << k + 1;
  }
}

// A truncated list keeps its whole list past its end: query 2 lists 1 of 4 candidates
// (R = 1, not retrieved); query 1 lists all 3 (R = 1, at rank 2). Relevant 2, irrelevant 5.
//   k = 1: tp 0, listed 2, fp 2: precision 0, recall 0, fallout 2/5
//   k = 2: tp 1, listed 3, fp 2: precision 1/3, recall 1/2, fallout 2/5
//   k = 3: tp 1, listed 4, fp 3: precision 1/4, recall 1/2, fallout 3/5
TEST(RetrievalMetrics, CutoffCurveWithTruncatedLists) {
  const std::vector<JudgedRanking> rankings = {Flags({0, 1, 0}, 1, 3), Flags({0}, 1, 4)};
  const std::vector<CurvePoint> c = CutoffCurve(rankings);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_NEAR(c[0].precision, 0, 1e-12);
  EXPECT_NEAR(c[0].fallout, 2.0 / 5, 1e-12);
  EXPECT_NEAR(c[1].precision, 1.0 / 3, 1e-12);
  EXPECT_NEAR(c[1].recall, 0.5, 1e-12);
  EXPECT_NEAR(c[2].precision, 1.0 / 4, 1e-12);
  EXPECT_NEAR(c[2].fallout, 3.0 / 5, 1e-12);
  EXPECT_THROW(CutoffCurve(std::vector<JudgedRanking>{Flags({1, 1}, 1, 4)}),
               std::invalid_argument);
}

TEST(RetrievalMetrics, RankByDistanceBreaksTiesByIndexAndPutsNanLast) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> d = {0.5, 0.1, 0.5, nan, 0.2, 0.05};
  EXPECT_EQ(RankByDistance(d), (std::vector<int>{5, 1, 4, 0, 2, 3}));
  EXPECT_EQ(RankByDistance(d, 1), (std::vector<int>{5, 4, 0, 2, 3}));
}

TEST(RetrievalMetrics, PrecisionAt1) {
  EXPECT_EQ(PrecisionAt1(Flags({1, 0}, 1, 2)), 1.0);
  EXPECT_EQ(PrecisionAt1(Flags({0, 1}, 1, 2)), 0.0);
  EXPECT_EQ(PrecisionAt1(Flags({}, 1, 2)), 0.0);
}

}  // namespace
}  // namespace textile::query
