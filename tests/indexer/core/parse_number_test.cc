#include "indexer/core/parse_number.h"

#include <gtest/gtest.h>

namespace textile {
namespace {

TEST(ParseNumber, WholeTextOrNothing) {
  EXPECT_EQ(ParseFiniteDouble("1.5"), 1.5);
  EXPECT_EQ(ParseFiniteDouble(" +2e-3\r"), 2e-3);
  EXPECT_EQ(ParseFiniteDouble("-0.25\t"), -0.25);
  for (const char* bad : {"1.5x", "", " ", "x1", "1.5 2", "nan", "inf", "-inf", "1e999", "+", "0x10"})
    EXPECT_FALSE(ParseFiniteDouble(bad)) << "'" << bad << "'";
  EXPECT_EQ(ParseInt("612"), 612);
  EXPECT_EQ(ParseInt(" -3 "), -3);
  for (const char* bad : {"12abc", "1.0", "", "3 4", "99999999999"})
    EXPECT_FALSE(ParseInt(bad)) << "'" << bad << "'";
}

TEST(SplitFields, TrimsAndDropsBlankFields) {
  using Fields = std::vector<std::string>;
  EXPECT_EQ(SplitFields("0, 30,60 ", ','), (Fields{"0", "30", "60"}));
  EXPECT_EQ(SplitFields(" 0,45 ;; 90,30;", ';'), (Fields{"0,45", "90,30"}));
  EXPECT_EQ(SplitFields("a,,\tb\t,", ','), (Fields{"a", "b"}));
  EXPECT_TRUE(SplitFields("", ',').empty());
  EXPECT_TRUE(SplitFields(" , ", ',').empty());
}

}  // namespace
}  // namespace textile
