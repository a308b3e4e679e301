#include "indexer/features/feature_extractor.h"

#include <thread>

#include <gtest/gtest.h>

#include "tests/testing/procedural_texture.h"

namespace textile::features {
namespace {

TEST(FeatureExtractor, SharedAcrossThreadsGivesIdenticalVectors) {
  const FeatureExtractor extractor;
  std::vector<Surface> surfaces;
  for (int i = 0; i < 4; ++i)
    surfaces.push_back(testing::RenderTexture(testing::RandomTexture(20 + i), 72, 56 + 2 * i, 0, "t"));
  std::vector<std::vector<FeatureVector>> parallel(surfaces.size());
  {
    std::vector<std::thread> threads;  // new sizes: filter sets and plans built concurrently
    for (size_t i = 0; i < surfaces.size(); ++i)
      threads.emplace_back([&, i] { parallel[i] = extractor.Extract(surfaces[i]); });
    for (auto& t : threads) t.join();
  }
  for (size_t i = 0; i < surfaces.size(); ++i) {
    const auto serial = extractor.Extract(surfaces[i]);
    ASSERT_EQ(serial.size(), parallel[i].size());
    for (size_t k = 0; k < serial.size(); ++k) EXPECT_EQ(serial[k].values, parallel[i][k].values);
  }
}

TEST(FeatureExtractor, SubsetKeepsTheRequestedOrderAndSkipsMissingData) {
  Surface s = testing::RenderTexture(testing::RandomTexture(1), 32, 32, 0, "t");
  s.has_geometry = false;
  EXPECT_EQ(FeatureExtractor::AvailableDataTypes(s), std::vector<DataType>{DataType::kAlbedo});
  const DataType data[] = {DataType::kGradient, DataType::kAlbedo};
  const Method methods[] = {Method::kPolarogram, Method::kRing};
  const auto v = FeatureExtractor().Extract(s, data, methods);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].method, Method::kPolarogram);
  EXPECT_EQ(v[1].method, Method::kRing);
  EXPECT_EQ(v[0].data, DataType::kAlbedo);
}

TEST(FeatureExtractor, SubsetEqualsTheFullRun) {
  const Surface s = testing::RenderTexture(testing::RandomTexture(2), 40, 40, 0, "t");
  const auto all = FeatureExtractor().Extract(s);
  const Method methods[] = {Method::kMr4};
  const DataType data[] = {DataType::kNormal};
  const auto one = FeatureExtractor().Extract(s, data, methods);
  ASSERT_EQ(one.size(), 1u);
  for (const FeatureVector& fv : all)
    if (fv.data == DataType::kNormal && fv.method == Method::kMr4) {
      EXPECT_EQ(fv.values, one[0].values);
    }
}

TEST(FeatureExtractor, WindowOptionChangesOnlyFilterBanks) {
  const Surface s = testing::RenderTexture(testing::RandomTexture(3), 48, 48, 0, "t");
  ExtractorOptions thesis;
  thesis.window = Window::kNone;
  const auto a = FeatureExtractor().Extract(s), b = FeatureExtractor(thesis).Extract(s);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].method == Method::kHistogram) {
      EXPECT_EQ(a[i].values, b[i].values);
    } else if (a[i].method == Method::kWedge) {
      EXPECT_NE(a[i].values, b[i].values);
    }
  }
}

TEST(FeatureExtractor, NormalChannelsOfAHeightFieldAreLongitudinal) {
  // n_x, n_y of a height field form a gradient (curl-free) field: its energy lies along the wave
  // vectors, so n_t carries almost nothing.
  const Surface s = testing::RenderTexture(testing::RandomTexture(4), 64, 64, 0, "t");
  const Method methods[] = {Method::kRing};
  const DataType data[] = {DataType::kNormal};
  const auto v = FeatureExtractor().Extract(s, data, methods);
  double l = 0, t = 0;
  for (int i = 1; i < 20; ++i) {  // skip DC
    l += v[0].raw[i];
    t += v[0].raw[20 + i];
  }
  EXPECT_LT(t, 0.05 * l);
}

}  // namespace
}  // namespace textile::features
