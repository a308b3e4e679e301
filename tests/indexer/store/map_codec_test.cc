#include "indexer/store/map_codec.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace textile::store {
namespace {

cv::Mat Ramp(int rows, int cols, int type) {
  cv::Mat m(rows, cols, type);
  cv::randu(m, 0, 255);
  return m;
}

bool Equal(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size()) return false;
  for (int r = 0; r < a.rows; ++r)
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  return true;
}

std::string DecodeError(const proto::Map& map) {
  try {
    DecodeMap(map);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "decoded";
}

TEST(MapCodec, EightBitMapsRoundTripExactlyInBothEncodings) {
  for (int type : {CV_8UC4, CV_8UC1})
    for (MapEncoding encoding : {MapEncoding::kPng, MapEncoding::kRaw}) {
      const cv::Mat image = Ramp(7, 13, type);
      const cv::Mat before = image.clone();
      const proto::Map map = EncodeMap(image, "k", encoding);
      EXPECT_EQ(map.kind(), "k");
      EXPECT_EQ(map.width(), 13);
      EXPECT_EQ(map.height(), 7);
      EXPECT_EQ(map.channels(), image.channels());
      EXPECT_EQ(map.encoding(), encoding == MapEncoding::kPng ? proto::Map::PNG : proto::Map::RAW_RGBA8);
      EXPECT_TRUE(Equal(DecodeMap(map), image)) << type << " " << static_cast<int>(encoding);
      // Encoding must not touch the caller's pixels (the PNG path swaps R and B into a copy).
      EXPECT_TRUE(Equal(image, before));
    }
}

TEST(MapCodec, PngKeepsRgbaOrder) {
  cv::Mat rgba(1, 1, CV_8UC4, cv::Scalar(10, 20, 30, 40));
  const cv::Mat back = DecodeMap(EncodeMap(rgba, "albedo", MapEncoding::kPng));
  EXPECT_EQ(back.at<cv::Vec4b>(0, 0), cv::Vec4b(10, 20, 30, 40));
}

TEST(MapCodec, FloatMapsRoundTripBitForBit) {
  cv::Mat image(5, 6, CV_32FC3);
  cv::randn(image, 0, 100);
  image.at<cv::Vec3f>(0, 0) = {-0.f, std::numeric_limits<float>::denorm_min(),
                               std::numeric_limits<float>::quiet_NaN()};
  image.at<cv::Vec3f>(4, 5) = {std::numeric_limits<float>::infinity(), 1e-38f, 3.4e38f};
  const proto::Map map = EncodeFloatMap(image, "normal");
  EXPECT_EQ(map.encoding(), proto::Map::RAW_FLOAT32);
  EXPECT_EQ(map.data().size(), 5u * 6 * 3 * 4);
  const cv::Mat back = DecodeMap(map);
  EXPECT_TRUE(Equal(back, image));  // bytes, so -0, NaN and denormals compare too
  EXPECT_TRUE(std::signbit(back.at<cv::Vec3f>(0, 0)[0]));

  // A view into a larger Mat (not continuous) encodes its own pixels only.
  cv::Mat big(10, 10, CV_32FC1);
  cv::randu(big, -1, 1);
  const cv::Mat roi = big(cv::Rect(2, 3, 4, 5));
  ASSERT_FALSE(roi.isContinuous());
  EXPECT_TRUE(Equal(DecodeMap(EncodeFloatMap(roi, "height")), roi));
}

TEST(MapCodec, EncodersRefuseOtherPixelTypes) {
  EXPECT_THROW(EncodeMap(cv::Mat(2, 2, CV_8UC3), "albedo", MapEncoding::kPng), std::invalid_argument);
  EXPECT_THROW(EncodeMap(cv::Mat(2, 2, CV_16UC4), "albedo", MapEncoding::kRaw), std::invalid_argument);
  EXPECT_THROW(EncodeMap(cv::Mat(2, 2, CV_32FC4), "albedo", MapEncoding::kRaw), std::invalid_argument);
  EXPECT_THROW(EncodeFloatMap(cv::Mat(2, 2, CV_8UC1), "height"), std::invalid_argument);
  EXPECT_THROW(EncodeFloatMap(cv::Mat(2, 2, CV_64FC1), "height"), std::invalid_argument);
}

TEST(MapCodec, MalformedMapsAreRejectedNamingTheKind) {
  const proto::Map raw = EncodeMap(Ramp(4, 4, CV_8UC4), "normalmap", MapEncoding::kRaw);
  proto::Map m = raw;
  m.mutable_data()->pop_back();
  EXPECT_NE(DecodeError(m).find("map 'normalmap': 63 bytes of data for 4 x 4 x 4"), std::string::npos)
      << DecodeError(m);

  m = raw;
  m.set_channels(3);
  EXPECT_NE(DecodeError(m).find("3 channels"), std::string::npos) << DecodeError(m);

  m = raw;
  m.set_width(0);
  EXPECT_NE(DecodeError(m).find("size 0 x 4"), std::string::npos) << DecodeError(m);

  m = raw;
  m.set_encoding(static_cast<proto::Map::Encoding>(7));
  EXPECT_NE(DecodeError(m).find("unknown encoding 7"), std::string::npos) << DecodeError(m);

  proto::Map png = EncodeMap(Ramp(4, 6, CV_8UC4), "albedo", MapEncoding::kPng);
  m = png;
  m.set_data("not a png");
  EXPECT_NE(DecodeError(m).find("map 'albedo': PNG data does not decode"), std::string::npos)
      << DecodeError(m);
  m = png;
  m.set_width(5);  // the PNG says 6
  EXPECT_NE(DecodeError(m).find("PNG declares 6 x 4, expected 5 x 4 x 4"), std::string::npos)
      << DecodeError(m);
  // A header declaring 20000 x 20000 over a record of that size: refused before decoding.
  m = png;
  std::string data = m.data();
  for (int at : {16, 20}) data.replace(at, 4, std::string("\x00\x00\x4e\x20", 4));
  m.set_data(data);
  m.set_width(20000);
  m.set_height(20000);
  EXPECT_NE(DecodeError(m).find("size 20000 x 20000 x 4 is over 67108864 pixels"), std::string::npos)
      << DecodeError(m);
  m = png;
  m.set_channels(1);  // a 4-channel PNG where a grey one is expected
  EXPECT_NE(DecodeError(m).find("expected 6 x 4 x 1"), std::string::npos) << DecodeError(m);

  proto::Map floats = EncodeFloatMap(cv::Mat(3, 3, CV_32FC3, cv::Scalar(1, 2, 3)), "normal");
  floats.set_channels(1);
  EXPECT_NE(DecodeError(floats).find("map 'normal': 108 bytes of data for 3 x 3 x 1 floats"),
            std::string::npos)
      << DecodeError(floats);
  floats.set_channels(5);
  EXPECT_NE(DecodeError(floats).find("5 channels"), std::string::npos) << DecodeError(floats);
}

TEST(MapCodec, ParsesEncodingNames) {
  EXPECT_EQ(ParseMapEncoding("png"), MapEncoding::kPng);
  EXPECT_EQ(ParseMapEncoding("raw"), MapEncoding::kRaw);
  try {
    ParseMapEncoding("jpeg");
    FAIL() << "accepted jpeg";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("jpeg"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace textile::store
