#pragma once

#include <stdexcept>
#include <string>

#include "proto/textile/v1/render.pb.h"
#include "render/sample_maps.h"
#include "render/scene.h"

namespace textile::render {

// A request the service refuses (gRPC INVALID_ARGUMENT); what() names the sample and the cause.
class InvalidRequest : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct RequestLimits {
  int max_width = 2048;
  int max_height = 2048;
  int max_linear_steps = 256;
  int max_binary_steps = 16;
  double max_tiling = 64;
  double max_relief_scale = 100;
};

// Defaults (docs/render.md): teapot (the plane with the top camera), relief-shadow, one
// white directional light from (-1, -1, 2), the orbit camera (30, 35, 3.2, fov 40), 512 x 512,
// tiling 1, mid-grey background, display (sRGB) output.
Scene SceneFromRequest(const v1::RenderRequest& request, const RequestLimits& limits);

// The size of a top view once the maps are known: by default one pixel per texel (map size times
// tiling). Checks the limits in every case.
void ResolveSize(const v1::RenderRequest& request, const SampleMaps& maps, const RequestLimits& limits,
                 Scene* scene);

}  // namespace textile::render
