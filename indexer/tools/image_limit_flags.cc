#include "indexer/tools/image_limit_flags.h"

#include <cstdint>

#include "indexer/io/image_header.h"

namespace textile::tools {

void AddImageLimitFlags(CLI::App& app) {
  app.add_option_function<uint64_t>(
         "--max-image-pixels",
         [](uint64_t n) {
           io::ImageLimits limits = io::GetImageLimits();
           limits.max_pixels = n;
           io::SetImageLimits(limits);
         },
         "refuse an image whose header declares more pixels than this, before decoding it")
      ->check(CLI::PositiveNumber)
      ->default_str(std::to_string(io::kDefaultMaxImagePixels));
  app.add_option_function<uint64_t>(
         "--max-decoded-bytes",
         [](uint64_t n) {
           io::ImageLimits limits = io::GetImageLimits();
           limits.max_decoded_bytes = n;
           io::SetImageLimits(limits);
         },
         "refuse a sample (or an upload) whose images would decode to more bytes than this "
         "together (12 a pixel), before decoding any")
      ->check(CLI::PositiveNumber)
      ->default_str(std::to_string(io::kDefaultMaxDecodedBytes));
}

}  // namespace textile::tools
