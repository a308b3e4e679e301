#pragma once

#include <optional>
#include <string_view>

#include <opencv2/core.hpp>

// A fast path for the captures' PNGs (the captures' decode was the largest stage outside the
// compute): whole-buffer inflate with libdeflate and the rows unfiltered and scaled straight into
// the float image, instead of OpenCV's libpng decode (zlib, row copies, BGR order) followed by a
// colour swap and a scale, each to a new image.
namespace textile::io {

// The PNG in `bytes` as linear RGB float (CV_32FC3; 8-bit samples / 255, 16-bit / 65535, grey
// replicated), bit for bit what DecodeLinearImageOpenCv makes of it, when it is a plain PNG:
// non-interlaced 8- or 16-bit grey or RGB, no palette, no transparency (tRNS), no eXIf. Every
// other file, valid or not, gives nullopt, and the caller decodes it with OpenCV, so rare
// formats and every corrupt or truncated file behave and fail exactly as before: the fast path
// only answers when the file passes every check libpng makes (chunk CRCs of IHDR, IDAT and
// IEND, the zlib stream's Adler-32, exactly the image's bytes inflated from exactly the IDAT
// data, filter types 0-4, libpng's and OpenCV's size limits).
std::optional<cv::Mat> DecodePngLinearRgb(std::string_view bytes);

// The same fast path for masks: a plain 8-bit grey PNG as CV_8UC1, bit for bit what
// cv::imdecode(IMREAD_GRAYSCALE) gives; nullopt for every other file (RGB masks included).
std::optional<cv::Mat> DecodePngGrey8(std::string_view bytes);

}  // namespace textile::io
