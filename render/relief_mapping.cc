#include "render/relief_mapping.h"

namespace textile::render {

const std::string& ReliefMappingGlsl() {
  static const std::string kSource = R"glsl(
uniform sampler2D u_normalmap;
uniform sampler2D u_height;     // the normalmap's alpha as 16-bit red: filtered in full precision
uniform vec2 u_map_size;        // W, H in texels
uniform mat2 u_unrotate;        // R(-rotation): a surface point to the sample's own frame
uniform vec2 u_tile_centre;     // (W / 2, H / 2)
uniform float u_depth_range;    // pixels between the relief's top and bottom
uniform float u_steps_per_texel;
uniform int u_min_steps;
uniform int u_max_steps;
uniform int u_binary_steps;

// The mip level of the polygon's own footprint, computed once per fragment from the texture
// coordinate's derivatives (isotropic, as GL's own choice): loops have no implicit derivatives,
// and one level for every lookup is what keeps a software rasteriser fast (textureGrad would
// recompute it per lookup).
float g_lod;
float g_march_lod;  // g_lod rounded: the marches' many lookups read one level (bilinear, not trilinear)

vec2 MapCoord(vec2 p) {
  vec2 q = u_unrotate * (p - u_tile_centre) + u_tile_centre;
  return vec2(q.x / u_map_size.x, -q.y / u_map_size.y);  // row 0 of the map at the top
}

float ReliefDepth(vec2 p) {
  return (1.0 - textureLod(u_height, MapCoord(p), g_march_lod).r) * u_depth_range;
}

// Steps per texel of the level the march reads: a texel of mip level L spans 2^L base texels, and
// sampling it more densely than that finds nothing new.
int StepCount(float footprint_texels, int least) {
  float level_texels = footprint_texels * exp2(-g_march_lod);
  return clamp(int(ceil(level_texels * u_steps_per_texel)), least, max(u_max_steps, least));
}

// The view ray enters the top plane at p0 and moves `travel` texels sideways per texel of depth.
// Returns the first point on the heightfield along it: (x, y, depth).
vec3 ReliefIntersect(vec2 p0, vec2 travel) {
  int n = StepCount(length(travel) * u_depth_range, u_min_steps);
  float dz = u_depth_range / float(n);
  float depth = 0.0;
  for (int i = 1; i <= n; ++i) {
    depth = float(i) * dz;
    if (depth >= ReliefDepth(p0 + travel * depth)) break;
  }
  float lo = depth - dz;
  float hi = depth;
  for (int j = 0; j < u_binary_steps; ++j) {
    float mid = 0.5 * (lo + hi);
    if (mid >= ReliefDepth(p0 + travel * mid)) hi = mid; else lo = mid;
  }
  vec2 p = p0 + travel * hi;
  return vec3(p, ReliefDepth(p));
}

// 1 when the light, rising 1 texel for every `travel` texels sideways, reaches the point (p,
// depth) without passing under the heightfield; 0 otherwise. One alpha step (depth range / 255)
// of tolerance absorbs the filtering of 8-bit heights.
float ReliefVisibility(vec2 p, float depth, vec2 travel) {
  int n = StepCount(length(travel) * depth, 1) + 1;
  float bias = u_depth_range / 1024.0;
  for (int k = 1; k < n; ++k) {
    float rise = depth * float(k) / float(n);
    if (ReliefDepth(p + travel * rise) < depth - rise - bias) return 0.0;
  }
  return 1.0;
}
)glsl";
  return kSource;
}

}  // namespace textile::render
