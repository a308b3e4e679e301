#include "indexer/store/gpu_maps.h"

#include <cmath>

#include <gtest/gtest.h>

namespace textile::store {
namespace {

// 40 x 25 pixels: the brightest albedo channel of pixel i is i / 1000 (cycling through r, g, b),
// the left half of row 0 masked out and made brighter than everything else.
Surface RampSurface() {
  Surface s;
  s.has_geometry = true;
  s.albedo = cv::Mat(25, 40, CV_32FC3, cv::Scalar(0, 0, 0));
  s.mask = cv::Mat(25, 40, CV_8UC1, cv::Scalar(255));
  s.normal = cv::Mat(25, 40, CV_32FC3);
  s.height = cv::Mat(25, 40, CV_32FC1);
  for (int i = 0; i < 1000; ++i) {
    const int y = i / 40, x = i % 40;
    cv::Vec3f& a = s.albedo.at<cv::Vec3f>(y, x);
    a[i % 3] = i / 1000.f;
    a[(i + 1) % 3] = i / 2000.f;
    const float nx = std::sin(i * 0.01f) * 0.5f, ny = std::cos(i * 0.013f) * 0.5f;
    s.normal.at<cv::Vec3f>(y, x) = {nx, ny, std::sqrt(1 - nx * nx - ny * ny)};
    s.height.at<float>(y, x) = 3.f - i * 0.01f;
  }
  for (int x = 0; x < 20; ++x) {
    s.mask.at<uchar>(0, x) = 0;
    s.albedo.at<cv::Vec3f>(0, x) = {50, 50, 50};
    s.height.at<float>(0, x) = 1000;
  }
  return s;
}

TEST(GpuMaps, AlbedoScaledByTheMaskedNinetyNinePointFivePercentile) {
  const Surface s = RampSurface();
  const GpuMaps maps = EncodeGpuMaps(s);
  // 980 pixels inside, values 20/1000 .. 999/1000: the 975th (0-based, floor(0.995 * 980)).
  EXPECT_FLOAT_EQ(maps.albedo_scale, 1.f / ((20 + 975) / 1000.f));
  ASSERT_EQ(maps.albedo_rgba.type(), CV_8UC4);
  for (int y = 0; y < 25; ++y)
    for (int x = 0; x < 40; ++x) {
      const cv::Vec4b p = maps.albedo_rgba.at<cv::Vec4b>(y, x);
      const cv::Vec3f a = s.albedo.at<cv::Vec3f>(y, x);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(p[c], std::min(255.f, std::round(a[c] * 255 * maps.albedo_scale)), 1) << y << "," << x;
      EXPECT_EQ(p[3], 255);  // gloss
    }
}

TEST(GpuMaps, NormalsInRgbHeightOverTheMaskedRangeInAlpha) {
  const Surface s = RampSurface();
  const GpuMaps maps = EncodeGpuMaps(s);
  EXPECT_FLOAT_EQ(maps.height_offset, 3.f - 999 * 0.01f);  // the masked-out 1000 is ignored
  EXPECT_FLOAT_EQ(maps.height_scale, (999 - 20) * 0.01f);
  ASSERT_EQ(maps.normalmap_rgba.type(), CV_8UC4);
  for (int y = 1; y < 25; ++y)
    for (int x = 0; x < 40; ++x) {
      const cv::Vec4b p = maps.normalmap_rgba.at<cv::Vec4b>(y, x);
      const cv::Vec3f n = s.normal.at<cv::Vec3f>(y, x);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], std::round(n[c] * 127.5 + 127.5), 1);
      const float h = (s.height.at<float>(y, x) - maps.height_offset) / maps.height_scale;
      EXPECT_NEAR(p[3], std::round(h * 255), 1) << y << "," << x;
    }
}

TEST(GpuMaps, AnAlbedoOnlySurfaceIsFlat) {
  Surface s = RampSurface();
  s.has_geometry = false;
  s.normal.release();
  s.height.release();
  const GpuMaps maps = EncodeGpuMaps(s);
  EXPECT_EQ(maps.height_scale, 1.f);
  EXPECT_EQ(maps.height_offset, 0.f);
  for (int y = 0; y < 25; ++y)
    for (int x = 0; x < 40; ++x) EXPECT_EQ(maps.normalmap_rgba.at<cv::Vec4b>(y, x), cv::Vec4b(128, 128, 255, 0));
}

}  // namespace
}  // namespace textile::store
