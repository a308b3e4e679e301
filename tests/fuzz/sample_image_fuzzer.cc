// Image decoding of a sample (io::ReadLinearImage: PNG or TIFF, 8/16 bit, grey or RGB, to linear
// float RGB): refuses with SampleError.
#include <cmath>

#include "indexer/core/sample_error.h"
#include "indexer/io/diligent_format.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // PNG or TIFF by the first bytes, as a scanner names its files.
  const bool tiff = size >= 2 && (data[0] == 'I' || data[0] == 'M') && data[1] == data[0];
  const auto path = textile::fuzz::InputFile(data, size, tiff ? "img.tif" : "img.png");
  try {
    const cv::Mat image = textile::io::ReadLinearImage(path, "fuzz");
    if (image.type() != CV_32FC3 || !cv::checkRange(image)) __builtin_trap();
  } catch (const textile::SampleError&) {
  }
  return 0;
}
