#pragma once

namespace textile::render {

// Martin Newell's teapot (1975, public domain) as distributed in the Utah "teaset": 306 control
// points, 32 bicubic patches of 16 point indices each (rim 0-3, body 4-11, handle 12-15,
// spout 16-19, lid 20-27, bottom 28-31), z up. Index k of a patch is C_ij with i = k % 4 along
// the patch's u (around the body) and j = k / 4 along v (down the profile).
extern const float kTeapotVertices[306][3];
extern const int kTeapotPatches[32][16];

}  // namespace textile::render
