#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "indexer/core/photometric_sample.h"

// The DiLiGenT directory format (DESIGN.md, Formats; Shi et al., CVPR 2016): reader and writer.
namespace textile::io {

// Reads a sample; throws textile::SampleError naming the sample and the cause on any bad input
// (missing or corrupt files, mismatched sizes, wrong light counts, zero or NaN lights, empty mask).
PhotometricSample ReadPhotometricSample(const std::filesystem::path& path, const std::string& id);

// The files ReadPhotometricSample reads from a DiLiGenT directory, in a fixed order:
// filenames.txt, the light files and mask.png where present, then the images (as listed, or by
// the reader's rule without a list). Ground-truth and other side files are not inputs and are
// left out (what a content hash covers: index/content_hash.h).
std::vector<std::filesystem::path> SampleInputFiles(const std::filesystem::path& dir,
                                                    const std::string& id);

// Reads a DiLiGenT light file (light_directions.txt, light_intensities.txt): one line of three
// finite numbers per light, blank lines skipped. Strict: "1.5x 0 1", "nan 0 1" or a fourth
// number are refused with a SampleError naming the sample, the file and the line.
std::vector<cv::Vec3d> ReadLightTriples(const std::filesystem::path& path, const std::string& id);

// Reads one image file into CV_32FC3 RGB in [0, 1]; throws SampleError on failure.
cv::Mat ReadLinearImage(const std::filesystem::path& path, const std::string& id);

// True when a path names a file that OpenCV reads as an image (by extension).
bool IsImageFile(const std::filesystem::path& path);

// Linear RGB float (CV_32FC3) -> 16-bit BGR for cv::imwrite (round to nearest, clipped to
// [0, 65535]): how captures are stored.
cv::Mat QuantiseToPng16(const cv::Mat& rgb);

// Writes a sample in DiLiGenT format, the inverse of ReadPhotometricSample (the one writer: synth,
// tests, benchmarks): 16-bit RGB PNGs named by sample.filenames (QuantiseToPng16),
// filenames.txt, light_directions.txt and light_intensities.txt (one "%.9g %.9g %.9g" line per
// light, directions as given; intensities 1 when the sample has none) and, when the sample has a
// mask, mask.png (8-bit). Creates the directory and overwrites files of the same names; throws
// std::runtime_error when a file cannot be written, std::invalid_argument when the sample's
// lists disagree in length.
void WritePhotometricSample(const std::filesystem::path& dir, const PhotometricSample& sample);

}  // namespace textile::io
