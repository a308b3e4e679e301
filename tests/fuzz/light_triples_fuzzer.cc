// light_directions.txt and light_intensities.txt (one reader: io::ReadLightTriples).
#include "indexer/core/sample_error.h"
#include "indexer/io/diligent_format.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = textile::fuzz::InputFile(data, size, "light_directions.txt");
  try {
    for (const auto& l : textile::io::ReadLightTriples(path, "fuzz"))
      for (int k = 0; k < 3; ++k)
        if (!std::isfinite(l[k])) __builtin_trap();  // the reader promises finite numbers
  } catch (const textile::SampleError&) {
  }
  return 0;
}
