// The .npy reader, io::ReadNpy (float maps, surfaces): refuses with std::runtime_error.
#include <stdexcept>

#include "indexer/io/npy.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = textile::fuzz::InputFile(data, size, "map.npy");
  try {
    const cv::Mat m = textile::io::ReadNpy(path);
    // What it returns is whole: no more bytes than the file holds.
    if (m.total() * m.elemSize() > size) __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
