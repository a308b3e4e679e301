#pragma once

#include <opencv2/core.hpp>

#include "render/sample_maps.h"
#include "render/scene.h"

namespace textile::render {

struct ReferenceOptions {
  double step_texels = 0.05;  // largest sideways step of every ray through the heightfield
  int depth_steps = 400;      // and at least this many steps over the relief's depth
  int bisections = 40;
};

// The CPU reference of the GPU path (docs/render.md, "Accuracy"): the same scene on the plane,
// ray-marched through the same heightfield finely enough to be exact to 8 bits (double precision,
// steps of 1/20 texel, 40 bisections, no mipmaps: test views should magnify the map), with the same
// lighting equations, texture filtering (bilinear, repeat) and output encoding. The plane casts
// no scene shadow, so relief-shadow equals relief. The camera must see the plane's front
// (elevation > 0). Returns CV_8UC4, row 0 at the top.
cv::Mat RenderReference(const Scene& scene, const SampleMaps& maps, const ReferenceOptions& options = {});

// Peak signal-to-noise ratio of the RGB channels of two CV_8UC4 images, in dB (infinity when equal).
double Psnr(const cv::Mat& a, const cv::Mat& b);

}  // namespace textile::render
