#include "query/eval/curve_analysis.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace textile::eval {
namespace {

TEST(BreakingPoint, ErrorDoublingIsInterpolatedBetweenTheSweepPoints) {
  const std::vector<double> x = {0, 1, 2, 4}, y = {1.0, 1.5, 2.5, 6};
  const auto p = FindBreakingPoint(x, y, 0, +1, kErrorDoubles);
  ASSERT_TRUE(p);
  EXPECT_FALSE(p->refused);
  EXPECT_NEAR(p->x, 1.5, 1e-12);  // 2.0 lies halfway between 1.5 (x 1) and 2.5 (x 2)
}

TEST(BreakingPoint, SearchesTowardsSmallerValuesFromTheReference) {
  // Fewer lights: the error grows as x falls from the reference (the last point).
  const std::vector<double> x = {3, 4, 6, 12}, y = {9, 3, 2.2, 2};
  const auto p = FindBreakingPoint(x, y, 3, -1, kErrorDoubles);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 4 - (4.0 - 3) / (9 - 3) * 1, 1e-12);  // 4 between x 4 (3) and x 3 (9)
  EXPECT_FALSE(FindBreakingPoint(x, y, 3, +1, kErrorDoubles));  // nothing above the last point
}

TEST(BreakingPoint, MapFallingByATenthAndARefusal) {
  const std::vector<double> x = {0, 45, 90, 135}, y = {1.0, 0.95, 0.85, 0.5};
  const auto p = FindBreakingPoint(x, y, 0, +1, kMapFallsByATenth);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 45 + 0.5 * 45, 1e-9);  // 0.9 halfway between 0.95 and 0.85
  const std::vector<double> refused = {1.0, 1.1, NAN, 5};
  const auto r = FindBreakingPoint(x, refused, 0, +1, kErrorDoubles);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->refused);
  EXPECT_EQ(r->x, 90);
  EXPECT_FALSE(FindBreakingPoint(x, std::vector<double>{1, 1.2, 1.9, 1.99}, 0, +1, kErrorDoubles));
  EXPECT_THROW(FindBreakingPoint(x, y, 4, +1, kErrorDoubles), std::invalid_argument);
}

TEST(ParetoFront, KeepsOnlyPointsNoOtherIsCheaperAndBetterThan) {
  //                             0    1    2    3    4    5
  const std::vector<double> cost = {1, 2, 2, 3, 10, NAN};
  const std::vector<double> value = {0.5, 0.4, 0.7, 0.7, 0.9, 1.0};
  EXPECT_EQ(ParetoFront(cost, value), (std::vector<int>{0, 2, 4}));
}

TEST(CheapestWithin, TheSmallestCostWithinOnePercentOfTheBest) {
  const std::vector<double> cost = {100, 40, 30, 8};
  const std::vector<double> value = {0.90, 0.895, 0.80, 0.892};
  EXPECT_EQ(CheapestWithin(cost, value, 0.01), 3);  // 0.892 >= 0.99 * 0.90
  EXPECT_EQ(CheapestWithin(cost, value, 0.001), 0);
  EXPECT_EQ(CheapestWithin(std::vector<double>{}, std::vector<double>{}, 0.01), -1);
}

}  // namespace
}  // namespace textile::eval
