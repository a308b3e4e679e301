// Image decoding of a sample (io::ReadLinearImage: PNG or TIFF, 8/16 bit, grey or RGB, to linear
// float RGB): refuses with SampleError. Whatever io::DecodePngLinearRgb's fast path decodes,
// OpenCV's decode (the path before it) must read too, to the same bits. Under a 4 Mpx limit
// (io::SetImageLimits), so that an image the limit lets through stays inside the fuzzer's
// memory limit and a header that declares more is a refusal.
#include <cmath>
#include <cstring>
#include <string_view>

#include "indexer/core/sample_error.h"
#include "indexer/io/diligent_format.h"
#include "indexer/io/image_header.h"
#include "indexer/io/png_fast_decode.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool limited =
      (textile::io::SetImageLimits({uint64_t{1} << 22, uint64_t{256} << 20}), true);
  (void)limited;
  // PNG or TIFF by the first bytes, as a scanner names its files.
  const bool tiff = size >= 2 && (data[0] == 'I' || data[0] == 'M') && data[1] == data[0];
  const auto path = textile::fuzz::InputFile(data, size, tiff ? "img.tif" : "img.png");
  try {
    const cv::Mat image = textile::io::ReadLinearImage(path, "fuzz");
    if (image.type() != CV_32FC3 || !cv::checkRange(image)) __builtin_trap();
  } catch (const textile::SampleError&) {
  }
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (const auto fast = textile::io::DecodePngLinearRgb(bytes)) {
    cv::Mat reference;
    try {
      reference = textile::io::DecodeLinearImageOpenCv(bytes, "img.png", "fuzz");
    } catch (const textile::SampleError&) {
      __builtin_trap();  // the fast path read a file OpenCV refuses
    }
    if (reference.size() != fast->size() || reference.type() != fast->type() ||
        std::memcmp(reference.data, fast->data, reference.total() * reference.elemSize()) != 0)
      __builtin_trap();
  }
  return 0;
}
