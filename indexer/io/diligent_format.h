#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "indexer/core/photometric_sample.h"

// The DiLiGenT directory format (docs/formats.md, "Captures"; Shi et al., CVPR 2016): reader and
// writer.
namespace textile::io {

// Reads a sample; throws textile::SampleError naming the sample and the cause on any bad input
// (missing or corrupt files, mismatched sizes, wrong light counts, zero or NaN lights, empty mask).
// The same as DecodePhotometricSample(ReadSampleFiles(path, id), id).
PhotometricSample ReadPhotometricSample(const std::filesystem::path& path, const std::string& id);

// One input file of a sample, read whole.
struct SampleFile {
  std::string name;   // file name (in the sample directory, or the plain image's own)
  std::string bytes;
};

// The files a sample's reader reads, each read from disk once: what a content hash covers
// (index/content_hash.h) and what DecodePhotometricSample decodes. For a DiLiGenT directory, in a
// fixed order: filenames.txt, the light files and mask.png where present, then the images (as
// listed, or by the reader's rule without a list) that exist. Ground-truth and other side files
// are not inputs and are left out. A plain image file is the one file.
struct SampleFiles {
  std::filesystem::path path;
  bool single_image = false;             // a plain image file: an albedo-only sample
  std::vector<std::string> image_names;  // as listed or found (a missing one has no file)
  std::vector<SampleFile> files;
  const SampleFile* Find(std::string_view name) const;  // nullptr when absent
  uint64_t bytes() const;                                // summed over the files
};
// Throws SampleError when the path is missing or a file cannot be read.
SampleFiles ReadSampleFiles(const std::filesystem::path& path, const std::string& id);
// The same into `out`, whose earlier files' buffers are reused place by place: a reader of
// sample after sample keeps one SampleFiles, so that its buffers are not allocated, page-faulted
// and zeroed again for every sample (measured: the read stage halved at 512 x 512).
void ReadSampleFiles(const std::filesystem::path& path, const std::string& id, SampleFiles* out);
// The sample those bytes hold, with ReadPhotometricSample's checks and messages. Every image's
// header (and the mask's) is checked before any is decoded: each within the process's pixel
// limit, all of one size, their decoded bytes together within its byte budget (image_header.h).
PhotometricSample DecodePhotometricSample(const SampleFiles& files, const std::string& id);

// Reads a DiLiGenT light file (light_directions.txt, light_intensities.txt): one line of three
// finite numbers per light, blank lines skipped. Strict: "1.5x 0 1", "nan 0 1" or a fourth
// number are refused with a SampleError naming the sample, the file and the line.
std::vector<cv::Vec3d> ReadLightTriples(const std::filesystem::path& path, const std::string& id);

// Parses the text of a light file as ReadLightTriples does; `name` names it in messages.
std::vector<cv::Vec3d> ParseLightTriples(std::string_view text, const std::string& name,
                                         const std::string& id);

// Reads one image file into CV_32FC3 RGB in [0, 1]; throws SampleError on failure.
cv::Mat ReadLinearImage(const std::filesystem::path& path, const std::string& id);
// The same from the file's bytes; `name` names it in messages. The header is checked first
// (io::CheckImageHeader: PNG, TIFF or JPEG by signature, the process's pixel limit), so that a
// refused file allocates nothing. Plain 8/16-bit grey and RGB PNGs (the captures) then take
// io::DecodePngLinearRgb's fast path, everything else OpenCV's imdecode; the pixels are the
// same either way.
cv::Mat DecodeLinearImage(std::string_view bytes, const std::string& name, const std::string& id);
// DecodeLinearImage with OpenCV's imdecode for every file (after the same header check): the
// fast path's fallback, and the reference it is tested and benchmarked against.
cv::Mat DecodeLinearImageOpenCv(std::string_view bytes, const std::string& name,
                                const std::string& id);
// A mask image (mask.png) as CV_8UC1, 255 where a pixel is non-zero, after the same header
// check; throws SampleError naming `name`.
cv::Mat DecodeMask(std::string_view bytes, const std::string& name, const std::string& id);

// True when a path names a file of a format the readers decode (PNG, TIFF, JPEG: by extension).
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
