#include "indexer/store/map_codec.h"

#include <cstring>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace textile::store {
namespace {
constexpr int kPngLevel = 1;
}  // namespace

MapEncoding ParseMapEncoding(const std::string& name) { return kMapEncodingNames.Parse(name); }

proto::Map EncodeMap(const cv::Mat& rgba, const std::string& kind, MapEncoding encoding) {
  if (rgba.type() != CV_8UC4) throw std::invalid_argument("EncodeMap: expected CV_8UC4 for " + kind);
  proto::Map map;
  map.set_kind(kind);
  map.set_width(rgba.cols);
  map.set_height(rgba.rows);
  map.set_channels(4);
  if (encoding == MapEncoding::kPng) {
    cv::Mat bgra;
    cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
    std::vector<uchar> png;
    // Huffman-only after PNG's row filters: on 256 x 256 synthetic maps both smaller (-5..-12%)
    // and faster (4.1 vs 6.4 ms) than zlib level 1's default strategy (README, Speed).
    cv::imencode(".png", bgra, png,
                 {cv::IMWRITE_PNG_COMPRESSION, kPngLevel, cv::IMWRITE_PNG_STRATEGY,
                  cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY});
    map.set_encoding(proto::Map::PNG);
    map.set_data(png.data(), png.size());
  } else {
    const cv::Mat dense = rgba.isContinuous() ? rgba : rgba.clone();
    map.set_encoding(proto::Map::RAW_RGBA8);
    map.set_data(dense.data, dense.total() * 4);
  }
  return map;
}

cv::Mat DecodeMap(const proto::Map& map) {
  const std::string& data = map.data();
  if (map.encoding() == proto::Map::PNG) {
    std::vector<uchar> bytes(data.begin(), data.end());
    cv::Mat bgra = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    if (bgra.empty() || bgra.type() != CV_8UC4)
      throw std::runtime_error("map '" + map.kind() + "': PNG does not decode to 8-bit RGBA");
    cv::Mat rgba;
    cv::cvtColor(bgra, rgba, cv::COLOR_BGRA2RGBA);
    return rgba;
  }
  if (map.encoding() == proto::Map::RAW_RGBA8) {
    if (static_cast<size_t>(map.width()) * map.height() * 4 != data.size())
      throw std::runtime_error("map '" + map.kind() + "': raw size does not match width x height x 4");
    cv::Mat rgba(map.height(), map.width(), CV_8UC4);
    std::memcpy(rgba.data, data.data(), data.size());
    return rgba;
  }
  throw std::runtime_error("map '" + map.kind() + "': unsupported encoding for RGBA8");
}

}  // namespace textile::store
