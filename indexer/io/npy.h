#pragma once

#include <filesystem>

#include <opencv2/core.hpp>

namespace textile::io {

// NumPy .npy (format 1.0) for float maps: float32, row-major H x W x C (docs/formats.md).
// A single-channel Mat is written as H x W, a multi-channel one as H x W x C.
void WriteNpy(const std::filesystem::path& path, const cv::Mat& mat);

// Reads a little-endian float32 or float64 .npy of rank 2 or 3 (C <= 4) into a CV_32FC(C) Mat.
// Throws std::runtime_error naming the file on anything else, and on a shape of more pixels
// (H x W) than the process's limit (io::GetImageLimits), before the data is read.
cv::Mat ReadNpy(const std::filesystem::path& path);

}  // namespace textile::io
