#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "indexer/core/surface.h"

namespace textile::testing {

// Exact synthetic textures for tests and benchmarks: sums of oriented sinusoids with random wave
// vectors, for the height and for the albedo. Rotating one by theta is exact (the wave vectors
// rotate; no resampling), and the normals and g follow analytically from the height, so a rotated
// copy has exactly rotated maps (normals rotated in value too).
struct Wave {
  double frequency;  // cycles per pixel
  double angle_deg;  // direction of the wave vector, counter-clockwise, x right / y up
  double amplitude;
  double phase;
};

struct ProceduralTexture {
  std::vector<Wave> height;  // h in pixels
  std::vector<Wave> albedo;  // modulation s in about [-1, 1]
  double base[3];            // albedo = base + tint * s, per channel
  double tint[3];
};

// A random texture from a seed (frequencies 0.02-0.3 cycles/pixel, slopes up to ~0.6).
ProceduralTexture RandomTexture(uint32_t seed, int waves = 5);

// The texture on a rows x cols grid (centred), turned counter-clockwise by rotation_deg about the
// image centre. has_geometry = true, mask all 255.
Surface RenderTexture(const ProceduralTexture& texture, int rows, int cols, double rotation_deg,
                      const std::string& id);

}  // namespace textile::testing
