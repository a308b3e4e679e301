// Degenerate inputs give defined vectors (never a NaN) or a SampleError naming the sample.
#include <cmath>

#include <gtest/gtest.h>

#include "indexer/core/sample_error.h"
#include "indexer/features/feature_extractor.h"
#include "tests/testing/procedural_texture.h"

namespace textile::features {
namespace {

void ExpectAllFinite(const std::vector<FeatureVector>& vectors, size_t expected_count) {
  EXPECT_EQ(vectors.size(), expected_count);
  for (const FeatureVector& fv : vectors) {
    for (float v : fv.values)
      ASSERT_TRUE(std::isfinite(v)) << ToString(fv.data) << "/" << ToString(fv.method);
    for (double v : fv.raw)
      ASSERT_TRUE(std::isfinite(v)) << ToString(fv.data) << "/" << ToString(fv.method);
  }
}

const FeatureVector& Find(const std::vector<FeatureVector>& v, DataType d, Method m) {
  for (const FeatureVector& fv : v)
    if (fv.data == d && fv.method == m) return fv;
  throw std::runtime_error("missing");
}

class OddSizes : public ::testing::TestWithParam<cv::Size> {};

TEST_P(OddSizes, AllVectorsFinite) {
  const cv::Size size = GetParam();
  const Surface s = testing::RenderTexture(testing::RandomTexture(9), size.height, size.width, 0, "odd");
  ExpectAllFinite(FeatureExtractor().Extract(s), 3 * kAllMethods.size());
}

INSTANTIATE_TEST_SUITE_P(NonPowerOfTwoAndTiny, OddSizes,
                         ::testing::Values(cv::Size(612, 512), cv::Size(200, 133), cv::Size(8, 8),
                                           cv::Size(4, 4), cv::Size(7, 5)),
                         [](const auto& info) {
                           return std::to_string(info.param.width) + "x" +
                                  std::to_string(info.param.height);
                         });

TEST(BadInput, ConstantImageHasEnergyOnlyAtDc) {
  Surface s = testing::RenderTexture(testing::RandomTexture(1), 64, 64, 0, "const");
  s.albedo.setTo(cv::Scalar(0.5, 0.5, 0.5));
  s.normal.setTo(cv::Scalar(0, 0, 1));
  s.gradient.setTo(0);
  const auto v = FeatureExtractor().Extract(s);
  ExpectAllFinite(v, 3 * kAllMethods.size());
  // The rings see only the mean, through their Gaussian response at r = 0:
  // O / N = 0.25 |H_i(0)|^2 = 0.25 exp(-r_i^2 / sigma^2).
  const FeatureVector& ring = Find(v, DataType::kAlbedo, Method::kRing);
  for (int i = 0; i < 20; ++i) {
    const double rc = 0.05 * i;
    EXPECT_NEAR(ring.raw[i] / (64 * 64), 0.25 * std::exp(-rc * rc / (0.0125 * 0.0125)), 1e-9) << i;
  }
  EXPECT_NEAR(ring.values[0], std::log(0.25 + kLogEnergyFloor), 1e-6);
  EXPECT_NEAR(ring.values[19], std::log(kLogEnergyFloor), 1e-6);
  for (double x : Find(v, DataType::kAlbedo, Method::kWedge).raw) EXPECT_NEAR(x, 0, 1e-9);
  // All pixels in one histogram bin.
  const FeatureVector& hist = Find(v, DataType::kAlbedo, Method::kHistogram);
  EXPECT_FLOAT_EQ(*std::max_element(hist.values.begin(), hist.values.end()), 1.f);
  EXPECT_FLOAT_EQ(Find(v, DataType::kGradient, Method::kHistogram).values[0], 1.f);
}

TEST(BadInput, BlackImageIsDefined) {
  Surface s = testing::RenderTexture(testing::RandomTexture(1), 32, 32, 0, "black");
  s.albedo.setTo(0);
  const auto v = FeatureExtractor().Extract(s);
  ExpectAllFinite(v, 3 * kAllMethods.size());
  EXPECT_FLOAT_EQ(Find(v, DataType::kAlbedo, Method::kHistogram).values[0], 1.f);
}

TEST(BadInput, NanAndInfPixelsAreTreatedAsMasked) {
  const Surface clean = testing::RenderTexture(testing::RandomTexture(2), 64, 64, 0, "nan");
  Surface s = clean;
  s.albedo = clean.albedo.clone();
  s.normal = clean.normal.clone();
  s.gradient = clean.gradient.clone();
  s.albedo.at<cv::Vec3f>(3, 4)[1] = NAN;
  s.albedo.at<cv::Vec3f>(10, 20)[0] = INFINITY;
  s.normal.at<cv::Vec3f>(5, 5)[2] = -INFINITY;
  s.gradient.at<float>(7, 7) = NAN;
  const auto v = FeatureExtractor().Extract(s);
  ExpectAllFinite(v, 3 * kAllMethods.size());
  // Two bad albedo pixels of 4096 leave the histogram counting 4094.
  double count = 0;
  for (double c : Find(v, DataType::kAlbedo, Method::kHistogram).raw) count += c;
  EXPECT_EQ(count, 64 * 64 - 2);
}

TEST(BadInput, MaskLimitsTheHistogram) {
  Surface s = testing::RenderTexture(testing::RandomTexture(2), 32, 32, 0, "mask");
  s.mask = cv::Mat::zeros(32, 32, CV_8UC1);
  s.mask(cv::Rect(0, 0, 10, 10)).setTo(255);
  const auto v = FeatureExtractor().Extract(s);
  ExpectAllFinite(v, 3 * kAllMethods.size());
  double count = 0;
  for (double c : Find(v, DataType::kGradient, Method::kHistogram).raw) count += c;
  EXPECT_EQ(count, 100);
}

TEST(BadInput, NoValidPixelIsASampleError) {
  Surface s = testing::RenderTexture(testing::RandomTexture(2), 16, 16, 0, "allnan");
  s.albedo.setTo(cv::Scalar(NAN, NAN, NAN));
  try {
    FeatureExtractor().Extract(s);
    FAIL() << "expected SampleError";
  } catch (const SampleError& e) {
    EXPECT_EQ(e.sample(), "allnan");
  }
}

TEST(BadInput, TooSmallOrEmptyIsASampleError) {
  EXPECT_THROW(FeatureExtractor().Extract(testing::RenderTexture(testing::RandomTexture(2), 3, 8, 0, "tiny")),
               SampleError);
  EXPECT_THROW(FeatureExtractor().Extract(Surface{}), SampleError);
}

TEST(BadInput, AlbedoOnlySurfaceGivesAlbedoOnly) {
  Surface s = testing::RenderTexture(testing::RandomTexture(2), 32, 32, 0, "photo");
  s.has_geometry = false;
  const auto v = FeatureExtractor().Extract(s);
  ExpectAllFinite(v, kAllMethods.size());
  for (const FeatureVector& fv : v) EXPECT_EQ(fv.data, DataType::kAlbedo);
}

}  // namespace
}  // namespace textile::features
