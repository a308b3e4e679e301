#include "indexer/store/map_codec.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace textile::store {
namespace {

constexpr int kPngLevel = 1;
// RAW_FLOAT32 is little-endian on the wire; this build copies floats as they lie in memory.
static_assert(std::endian::native == std::endian::little, "RAW_FLOAT32 copy assumes little-endian");

[[noreturn]] void Malformed(const proto::Map& map, const std::string& cause) {
  throw std::runtime_error("map '" + map.kind() + "': " + cause);
}

std::string Shape(int width, int height, int channels) {
  return std::to_string(width) + " x " + std::to_string(height) + " x " + std::to_string(channels);
}

// A stored PNG map's IHDR (PNG spec 11.2.2) must declare the record's own size, and that size
// stay within the readers' default pixel limit (io::kDefaultMaxImagePixels, 64 Mi): checked
// before imdecode allocates for what a few bytes of deflate can declare.
constexpr uint64_t kMaxPngMapPixels = uint64_t{64} << 20;

void CheckPngSize(const proto::Map& map) {
  const std::string& d = map.data();
  if (d.size() < 24 || d.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || d.compare(12, 4, "IHDR") != 0)
    Malformed(map, "PNG data does not decode (no PNG signature and IHDR)");
  const auto be32 = [&](size_t i) {
    return uint64_t(uint8_t(d[i])) << 24 | uint64_t(uint8_t(d[i + 1])) << 16 |
           uint64_t(uint8_t(d[i + 2])) << 8 | uint64_t(uint8_t(d[i + 3]));
  };
  const uint64_t width = be32(16), height = be32(20);
  if (width != uint64_t(map.width()) || height != uint64_t(map.height()))
    Malformed(map, "PNG declares " + std::to_string(width) + " x " + std::to_string(height) +
                       ", expected " + Shape(map.width(), map.height(), map.channels()));
  if (width * height > kMaxPngMapPixels)
    Malformed(map, "size " + Shape(map.width(), map.height(), map.channels()) + " is over " +
                       std::to_string(kMaxPngMapPixels) + " pixels");
}

void SetShape(proto::Map* map, const cv::Mat& image, const std::string& kind) {
  map->set_kind(kind);
  map->set_width(image.cols);
  map->set_height(image.rows);
  map->set_channels(image.channels());
}

void SetDense(proto::Map* map, const cv::Mat& image) {
  const cv::Mat dense = image.isContinuous() ? image : image.clone();
  map->set_data(dense.data, dense.total() * dense.elemSize());
}

cv::Mat CopyDense(const proto::Map& map, int type) {
  // The shape is the record's word: compare it with the data before allocating (fuzzing found a
  // 4 GB shape over a few bytes of data).
  const uint64_t expected = uint64_t(std::max(0, map.width())) * uint64_t(std::max(0, map.height())) *
                            uint64_t(CV_ELEM_SIZE(type));
  if (map.width() <= 0 || map.height() <= 0 || expected != map.data().size())
    Malformed(map, std::to_string(map.data().size()) + " bytes of data for " +
                       Shape(map.width(), map.height(), map.channels()) +
                       (CV_MAT_DEPTH(type) == CV_32F ? " floats" : " bytes"));
  cv::Mat image(map.height(), map.width(), type);
  if (image.total() * image.elemSize() != map.data().size())
    Malformed(map, std::to_string(map.data().size()) + " bytes of data for " +
                       Shape(map.width(), map.height(), map.channels()) +
                       (CV_MAT_DEPTH(type) == CV_32F ? " floats" : " bytes"));
  std::memcpy(image.data, map.data().data(), map.data().size());
  return image;
}

}  // namespace

MapEncoding ParseMapEncoding(const std::string& name) { return kMapEncodingNames.Parse(name); }

proto::Map EncodeMap(const cv::Mat& image, const std::string& kind, MapEncoding encoding) {
  if (image.type() != CV_8UC4 && image.type() != CV_8UC1)
    throw std::invalid_argument("EncodeMap: expected CV_8UC4 or CV_8UC1 for " + kind);
  proto::Map map;
  SetShape(&map, image, kind);
  if (encoding == MapEncoding::kPng) {
    cv::Mat png_order;  // a new buffer: cvtColor into a header of `image` would convert it in place
    if (image.channels() == 4)
      cv::cvtColor(image, png_order, cv::COLOR_RGBA2BGRA);
    else
      png_order = image;
    std::vector<uchar> png;
    // Huffman-only after PNG's row filters: on 256 x 256 synthetic maps both smaller (-5..-12%)
    // and faster (4.1 vs 6.4 ms) than zlib level 1's default strategy (store_benchmark).
    cv::imencode(".png", png_order, png,
                 {cv::IMWRITE_PNG_COMPRESSION, kPngLevel, cv::IMWRITE_PNG_STRATEGY,
                  cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY});
    map.set_encoding(proto::Map::PNG);
    map.set_data(png.data(), png.size());
  } else {
    map.set_encoding(proto::Map::RAW_RGBA8);
    SetDense(&map, image);
  }
  return map;
}

proto::Map EncodeFloatMap(const cv::Mat& image, const std::string& kind) {
  if (image.depth() != CV_32F || image.channels() > 4)
    throw std::invalid_argument("EncodeFloatMap: expected CV_32FC1..4 for " + kind);
  proto::Map map;
  SetShape(&map, image, kind);
  map.set_encoding(proto::Map::RAW_FLOAT32);
  SetDense(&map, image);
  return map;
}

cv::Mat DecodeMap(const proto::Map& map) {
  if (map.width() <= 0 || map.height() <= 0)
    Malformed(map, "size " + std::to_string(map.width()) + " x " + std::to_string(map.height()));
  switch (map.encoding()) {
    case proto::Map::PNG: {
      if (map.channels() != 4 && map.channels() != 1)
        Malformed(map, std::to_string(map.channels()) + " channels (8-bit maps have 4 or 1)");
      // OpenCV asserts (throws cv::Exception) on an empty buffer (found by fuzzing): refuse first.
      if (map.data().empty()) Malformed(map, "no PNG data");
      CheckPngSize(map);
      const std::vector<uchar> bytes(map.data().begin(), map.data().end());
      cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
      const int type = CV_8UC(map.channels());
      if (decoded.empty()) Malformed(map, "PNG data does not decode");
      if (decoded.type() != type || decoded.cols != map.width() || decoded.rows != map.height())
        Malformed(map, "PNG decodes to " + Shape(decoded.cols, decoded.rows, decoded.channels()) +
                           (decoded.depth() == CV_8U ? "" : " (not 8-bit)") + ", expected " +
                           Shape(map.width(), map.height(), map.channels()));
      if (map.channels() == 1) return decoded;
      cv::Mat rgba;
      cv::cvtColor(decoded, rgba, cv::COLOR_BGRA2RGBA);
      return rgba;
    }
    case proto::Map::RAW_RGBA8:
      if (map.channels() != 4 && map.channels() != 1)
        Malformed(map, std::to_string(map.channels()) + " channels (8-bit maps have 4 or 1)");
      return CopyDense(map, CV_8UC(map.channels()));
    case proto::Map::RAW_FLOAT32:
      if (map.channels() < 1 || map.channels() > 4)
        Malformed(map, std::to_string(map.channels()) + " channels (float maps have 1 to 4)");
      return CopyDense(map, CV_32FC(map.channels()));
    default:
      Malformed(map, "unknown encoding " + std::to_string(static_cast<int>(map.encoding())));
  }
}

}  // namespace textile::store
