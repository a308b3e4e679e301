#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "indexer/core/photometric_sample.h"

// The DiLiGenT directory format (DESIGN.md, Formats; Shi et al., CVPR 2016): reader and writer.
namespace textile::io {

// Reads a sample; throws textile::SampleError naming the sample and the cause on any bad input
// (missing or corrupt files, mismatched sizes, wrong light counts, zero or NaN lights, empty mask).
PhotometricSample ReadPhotometricSample(const std::filesystem::path& path, const std::string& id);

// Reads one image file into CV_32FC3 RGB in [0, 1]; throws SampleError on failure.
cv::Mat ReadLinearImage(const std::filesystem::path& path, const std::string& id);

// True when a path names a file that OpenCV reads as an image (by extension).
bool IsImageFile(const std::filesystem::path& path);

// Writes a sample in DiLiGenT format (the inverse of ReadPhotometricSample): 16-bit RGB PNGs
// named by sample.filenames, filenames.txt, light_directions.txt, light_intensities.txt and,
// unless the mask is full, mask.png.
void WritePhotometricSample(const std::filesystem::path& dir, const PhotometricSample& sample);

}  // namespace textile::io
