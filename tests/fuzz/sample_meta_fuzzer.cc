// A samples column family record: proto::SampleMeta bytes, and a stored sample rebuilt from it
// with well-formed maps of a 4 x 4 sample (store::DecodeSurface), so the meta's own fields (size,
// geometry flag, keys) are what varies.
#include <stdexcept>

#include "indexer/store/map_codec.h"
#include "indexer/store/surface_records.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

std::vector<textile::proto::Map> WellFormedMaps() {
  using namespace textile::store;
  std::vector<textile::proto::Map> maps;
  maps.push_back(EncodeMap(cv::Mat(4, 4, CV_8UC1, cv::Scalar(255)), std::string(kMaskKind),
                           MapEncoding::kPng));
  maps.push_back(EncodeFloatMap(cv::Mat(4, 4, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5)),
                                std::string(kAlbedoLinearKind)));
  maps.push_back(
      EncodeFloatMap(cv::Mat(4, 4, CV_32FC3, cv::Scalar(0, 0, 1)), std::string(kNormalKind)));
  maps.push_back(EncodeFloatMap(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0)), std::string(kHeightKind)));
  return maps;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::vector<textile::proto::Map> maps = WellFormedMaps();
  textile::proto::SampleMeta meta;
  if (!meta.ParseFromArray(data, static_cast<int>(size))) return 0;
  try {
    const textile::Surface surface = textile::store::DecodeSurface(meta, maps);
    if (surface.albedo.cols != 4 || surface.albedo.rows != 4) __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
