// A maps column family record: proto::Map bytes, decoded (store::DecodeMap) and checked against a
// sample (store::DecodeSampleMap) as the render service and textile-store export do.
#include <stdexcept>

#include "indexer/store/map_codec.h"
#include "indexer/store/surface_records.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  textile::proto::Map map;
  if (!map.ParseFromArray(data, static_cast<int>(size))) return 0;  // the store says "corrupt"
  try {
    textile::store::DecodeMap(map);
  } catch (const std::runtime_error&) {
  }
  textile::proto::SampleMeta meta;
  meta.set_id("fuzz");
  meta.set_width(16);
  meta.set_height(16);
  meta.set_has_geometry(true);
  try {
    const cv::Mat image = textile::store::DecodeSampleMap(meta, map);
    if (image.cols != 16 || image.rows != 16) __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
