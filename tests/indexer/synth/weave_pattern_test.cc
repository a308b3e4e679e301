#include "indexer/synth/weave_pattern.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace textile::synth {
namespace {

class SynthWeaveAll : public ::testing::TestWithParam<Weave> {};

TEST_P(SynthWeaveAll, EveryYarnInterlaces) {
  // A yarn that never changes sides would not be held in the cloth.
  const WeavePattern w = MakeWeavePattern(GetParam());
  for (int end = 0; end < w.ends(); ++end) {
    int over = 0;
    for (int pick = 0; pick < w.picks(); ++pick) over += w.WarpOnTop(end, pick);
    EXPECT_GT(over, 0) << ToString(GetParam()) << " end " << end;
    EXPECT_LT(over, w.picks()) << ToString(GetParam()) << " end " << end;
  }
  for (int pick = 0; pick < w.picks(); ++pick) {
    int over = 0;
    for (int end = 0; end < w.ends(); ++end) over += w.WarpOnTop(end, pick);
    EXPECT_GT(over, 0) << ToString(GetParam()) << " pick " << pick;
    EXPECT_LT(over, w.ends()) << ToString(GetParam()) << " pick " << pick;
  }
}

TEST_P(SynthWeaveAll, NameRoundTripsAndPatternRepeats) {
  EXPECT_EQ(ParseWeave(ToString(GetParam())), GetParam());
  const WeavePattern w = MakeWeavePattern(GetParam());
  for (int end = -w.ends(); end < 2 * w.ends(); ++end)
    for (int pick = -w.picks(); pick < 2 * w.picks(); ++pick)
      EXPECT_EQ(w.WarpOnTop(end, pick), w.WarpOnTop(end + w.ends(), pick + 3 * w.picks()));
}

INSTANTIATE_TEST_SUITE_P(Weaves, SynthWeaveAll, ::testing::ValuesIn(AllWeaves()),
                         [](const auto& info) { return ToString(info.param); });

TEST(SynthWeave, PlainAlternatesBothWays) {
  const WeavePattern w = MakeWeavePattern(Weave::kPlain);
  ASSERT_EQ(w.ends(), 2);
  ASSERT_EQ(w.picks(), 2);
  for (int e = 0; e < 4; ++e)
    for (int p = 0; p < 4; ++p) {
      EXPECT_NE(w.WarpOnTop(e, p), w.WarpOnTop(e + 1, p));
      EXPECT_NE(w.WarpOnTop(e, p), w.WarpOnTop(e, p + 1));
    }
}

TEST(SynthWeave, TwillFloatsAndDiagonal) {
  struct Case {
    Weave weave;
    int up, n;
  };
  for (const Case c :
       {Case{Weave::kTwill21, 2, 3}, Case{Weave::kTwill22, 2, 4}, Case{Weave::kTwill31, 3, 4}}) {
    const WeavePattern w = MakeWeavePattern(c.weave);
    ASSERT_EQ(w.ends(), c.n);
    for (int e = 0; e < c.n; ++e) {
      int over = 0;
      for (int p = 0; p < c.n; ++p) {
        over += w.WarpOnTop(e, p);
        // The twill line: the pattern moves one end per pick.
        EXPECT_EQ(w.WarpOnTop(e, p), w.WarpOnTop(e + 1, p - 1));
      }
      EXPECT_EQ(over, c.up) << ToString(c.weave);
    }
  }
}

TEST(SynthWeave, SatinHasIsolatedInterlacings) {
  const WeavePattern w = MakeWeavePattern(Weave::kSatin5);
  ASSERT_EQ(w.ends(), 5);
  for (int e = 0; e < 5; ++e) {
    int under = 0;
    for (int p = 0; p < 5; ++p) {
      under += !w.WarpOnTop(e, p);
      // No two interlacings touch, not even diagonally (what makes satin smooth).
      if (!w.WarpOnTop(e, p))
        for (int de = -1; de <= 1; ++de)
          for (int dp = -1; dp <= 1; ++dp)
            if (de || dp) {
              EXPECT_TRUE(w.WarpOnTop(e + de, p + dp));
            }
    }
    EXPECT_EQ(under, 1);
  }
}

TEST(SynthWeave, BasketIsPlainInBlocks) {
  const WeavePattern basket = MakeWeavePattern(Weave::kBasket2),
                     plain = MakeWeavePattern(Weave::kPlain);
  for (int e = 0; e < 8; ++e)
    for (int p = 0; p < 8; ++p) EXPECT_EQ(basket.WarpOnTop(e, p), plain.WarpOnTop(e / 2, p / 2));
}

TEST(SynthWeave, HerringboneReverses) {
  const WeavePattern w = MakeWeavePattern(Weave::kHerringbone);
  ASSERT_EQ(w.ends(), 8);
  // Left half: diagonal one way; right half: the mirror image.
  for (int p = 0; p < 4; ++p)
    for (int e = 0; e < 4; ++e) EXPECT_EQ(w.WarpOnTop(e, p), w.WarpOnTop(7 - e, p));
}

TEST(SynthWeave, UnknownNameListsKnownOnes) {
  try {
    ParseWeave("zigzag");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("unknown weave 'zigzag'"), std::string::npos) << what;
    EXPECT_NE(what.find("herringbone"), std::string::npos) << what;
  }
  EXPECT_EQ(ParseWeave("twill"), Weave::kTwill22);
}

}  // namespace
}  // namespace textile::synth
