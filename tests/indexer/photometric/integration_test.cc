#include "indexer/photometric/integration.h"

#include <cmath>

#include <gtest/gtest.h>

#include "indexer/photometric/reconstruct.h"
#include "tests/testing/synthetic_capture.h"

namespace textile::photometric {
namespace {

double Rmse(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d = a - b;
  d -= cv::mean(d)[0];  // heights are defined up to a constant
  return std::sqrt(cv::mean(d.mul(d))[0]);
}

void Gradients(const textile::testing::Heightfield& field, cv::Mat* p, cv::Mat* q) {
  cv::Mat g;
  NormalsToGradients(field.NormalMap(), cv::Mat(field.size, field.size, CV_8UC1, cv::Scalar(255)),
                     p, q, &g);
}

TEST(Integration, FrankotChellappaIsExactOnPeriodicSurfaces) {
  textile::testing::Heightfield field;
  cv::Mat p, q;
  Gradients(field, &p, &q);
  const cv::Mat h = IntegrateGradients(p, q, {}, Integrator::kFrankotChellappa);
  EXPECT_LT(Rmse(h, field.HeightMap()), 1e-3);
}

TEST(Integration, HeightIncreasesUpwardsWithPositiveQ) {
  // h = y: q = 1, p = 0. Row 0 (top) is highest. DCT handles the non-periodic ramp.
  const int n = 32;
  cv::Mat p = cv::Mat::zeros(n, n, CV_32FC1), q = cv::Mat::ones(n, n, CV_32FC1);
  const cv::Mat h = IntegrateGradients(p, q, {}, Integrator::kDctPoisson);
  EXPECT_NEAR(h.at<float>(0, 5) - h.at<float>(n - 1, 5), n - 1, 1e-3);
}

TEST(Integration, DctPoissonIntegratesNonPeriodicSurfaces) {
  // h = 0.002 (x - 20)^2 - 0.001 x y + 0.05 y: not periodic, so FC's wrap-around hurts.
  const int n = 64;
  cv::Mat p(n, n, CV_32FC1), q(n, n, CV_32FC1), truth(n, n, CV_32FC1);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double x = c, y = n - 1 - r;
      truth.at<float>(r, c) = static_cast<float>(0.002 * (x - 20) * (x - 20) - 0.001 * x * y + 0.05 * y);
      p.at<float>(r, c) = static_cast<float>(0.004 * (x - 20) - 0.001 * y);
      q.at<float>(r, c) = static_cast<float>(-0.001 * x + 0.05);
    }
  const double dct = Rmse(IntegrateGradients(p, q, {}, Integrator::kDctPoisson), truth);
  const double fc = Rmse(IntegrateGradients(p, q, {}, Integrator::kFrankotChellappa), truth);
  EXPECT_LT(dct, 1e-3);
  EXPECT_GT(fc, 10 * dct);
}

TEST(Integration, ZeroLevelIsTheMaskedMean) {
  textile::testing::Heightfield field;
  cv::Mat p, q;
  Gradients(field, &p, &q);
  cv::Mat mask = cv::Mat::zeros(field.size, field.size, CV_8UC1);
  mask(cv::Rect(8, 8, 40, 30)).setTo(255);
  for (Integrator integrator : {Integrator::kFrankotChellappa, Integrator::kDctPoisson}) {
    const cv::Mat h = IntegrateGradients(p, q, mask, integrator);
    EXPECT_NEAR(cv::mean(h, mask)[0], 0.0, 1e-5);
    EXPECT_EQ(cv::countNonZero((h != 0) & (mask == 0)), 0);
  }
}

TEST(Integration, ParsesNames) {
  EXPECT_EQ(ParseIntegrator("fc"), Integrator::kFrankotChellappa);
  EXPECT_EQ(ParseIntegrator("dct"), Integrator::kDctPoisson);
  EXPECT_THROW(ParseIntegrator("poisson"), std::invalid_argument);
}

}  // namespace
}  // namespace textile::photometric
