#pragma once

#include <opencv2/core.hpp>

#include "indexer/core/surface.h"

namespace textile::store {

// The GPU form of a surface (docs/design.md, "The surface"), RGBA8 in R, G, B, A order, row 0 at
// the top.
struct GpuMaps {
  cv::Mat albedo_rgba;     // CV_8UC4: rgb = albedo * albedo_scale (clipped), a = gloss (255)
  cv::Mat normalmap_rgba;  // CV_8UC4: rgb = (n + 1) * 127.5, a = (h - height_offset) / height_scale
  float albedo_scale = 1;  // maps the 99.5th percentile of albedo to 1 (PS albedo is unbounded)
  float height_scale = 1;  // pixels of height per unit of alpha
  float height_offset = 0; // height (pixels) at alpha 0
};

GpuMaps EncodeGpuMaps(const Surface& surface);

// Converts an RGBA Mat (R, G, B, A order) to OpenCV's BGRA for cv::imwrite, and back.
cv::Mat RgbaToBgra(const cv::Mat& rgba);

}  // namespace textile::store
