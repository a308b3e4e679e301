#include "render/png_encoding.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace textile::render {
namespace {

cv::Mat Decode(const std::string& png) {
  return cv::imdecode(cv::Mat(1, static_cast<int>(png.size()), CV_8UC1, const_cast<char*>(png.data())),
                      cv::IMREAD_UNCHANGED);
}

TEST(EncodePng, RoundTripsRgbAndRgba) {
  cv::Mat rgba(37, 53, CV_8UC4);  // odd sizes: rows are not padded
  cv::randu(rgba, 0, 256);
  for (bool alpha : {false, true}) {
    SCOPED_TRACE(alpha ? "RGBA" : "RGB");
    const cv::Mat decoded = Decode(EncodePng(rgba, alpha, 1));
    ASSERT_EQ(decoded.channels(), alpha ? 4 : 3);
    cv::Mat expected;
    cv::cvtColor(rgba, expected, alpha ? cv::COLOR_RGBA2BGRA : cv::COLOR_RGBA2BGR);  // imdecode gives BGR(A)
    EXPECT_EQ(cv::norm(decoded, expected, cv::NORM_INF), 0);
  }
}

TEST(EncodePng, RefusesOtherPixelTypes) {
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_8UC3), false, 1), std::invalid_argument);
}

}  // namespace
}  // namespace textile::render
