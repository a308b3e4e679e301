#pragma once

#include <string>

namespace textile::render {

// GLSL of relief mapping (Policarpo, Oliveira & Comba 2005, "Real-time relief mapping on
// arbitrary polygonal surfaces"), included by the scene's fragment shader. All marching happens
// in texel units: x and y along the texture (y up, towards row 0 of the maps) and depth below the
// relief's top plane, which is where the polygon lies; the heightfield is the normalmap's alpha,
// depth = (1 - a) * u_depth_range with u_depth_range = height_scale * relief_scale pixels, so a
// pixel of height is one texel of depth (true scale). Texture repeat wraps the rays.
//   ReliefIntersect: linear search along the view ray (ReliefSteps: steps from the ray's
//     footprint, i.e. the view angle), then binary search of the first crossing.
//   ReliefVisibility: the self-shadow ray from that point towards a light, sampled the same way;
//     0 as soon as the heightfield rises above it.
const std::string& ReliefMappingGlsl();

}  // namespace textile::render
