// The Parseval fast path against the thesis's per-filter inverse-FFT path (§7.6.3), every method
// and data type, on even, odd and non-square sizes.
#include <cmath>
#include <tuple>

#include <gtest/gtest.h>

#include "indexer/features/feature_extractor.h"
#include "tests/testing/procedural_texture.h"

namespace textile::features {
namespace {

using Param = std::tuple<Method, cv::Size>;

class ParsevalMatchesReference : public ::testing::TestWithParam<Param> {};

TEST_P(ParsevalMatchesReference, WithinOnePpmPerElement) {
  const auto [method, size] = GetParam();
  const Surface s = testing::RenderTexture(testing::RandomTexture(11), size.height, size.width, 13, "ref");
  const FeatureExtractor extractor;
  const Method methods[] = {method};
  const auto fast = extractor.Extract(s, kAllDataTypes, methods);
  const auto ref = extractor.ExtractReference(s, kAllDataTypes, methods);
  ASSERT_EQ(fast.size(), 3u);
  ASSERT_EQ(ref.size(), 3u);
  for (size_t i = 0; i < fast.size(); ++i) {
    ASSERT_EQ(fast[i].raw.size(), ref[i].raw.size());
    double max_raw = 0;
    for (double r : ref[i].raw) max_raw = std::max(max_raw, std::fabs(r));
    double worst = 0;
    for (size_t k = 0; k < fast[i].raw.size(); ++k) {
      const double a = fast[i].raw[k], b = ref[i].raw[k];
      // Relative per element; elements that are exactly zero in exact arithmetic (e.g. DC-free
      // filters on a constant) are compared against 1e-12 of the vector's largest.
      const double rel = std::fabs(a - b) / std::max(std::fabs(b), 1e-12 * max_raw);
      worst = std::max(worst, rel);
    }
    EXPECT_LT(worst, 1e-6) << ToString(fast[i].data) << "/" << ToString(method);
    // Compared values: log energies (1e-6 relative in O is 1e-6 absolute in log O, plus two
    // float ulps), histogram fractions.
    for (size_t k = 0; k < fast[i].values.size(); ++k) {
      EXPECT_NEAR(fast[i].values[k], ref[i].values[k], 1e-6 + 2.5e-7 * std::fabs(ref[i].values[k]));
    }
  }
}

std::string Name(const ::testing::TestParamInfo<Param>& info) {
  const auto [m, s] = info.param;
  return ToString(m) + "_" + std::to_string(s.width) + "x" + std::to_string(s.height);
}

INSTANTIATE_TEST_SUITE_P(AllMethods, ParsevalMatchesReference,
                         ::testing::Combine(::testing::ValuesIn(kAllMethods),
                                            ::testing::Values(cv::Size(64, 64), cv::Size(45, 38),
                                                              cv::Size(50, 33))),
                         Name);

}  // namespace
}  // namespace textile::features
