#pragma once

#include <filesystem>

#include "indexer/core/photometric_sample.h"

namespace textile {

// Writes a sample in DiLiGenT format (the inverse of ReadPhotometricSample): 16-bit RGB PNGs
// named by sample.filenames, filenames.txt, light_directions.txt, light_intensities.txt and,
// unless the mask is full, mask.png.
void WritePhotometricSample(const std::filesystem::path& dir, const PhotometricSample& sample);

}  // namespace textile
