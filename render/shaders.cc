#include "render/shaders.h"

#include "render/relief_mapping.h"

namespace textile::render {

const std::string& SceneVertexShader() {
  static const std::string kSource = R"glsl(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_tangent;
layout(location = 3) in vec3 a_up;
layout(location = 4) in vec2 a_tex;
uniform mat4 u_view_projection;
out vec3 v_position;
out vec3 v_normal;
out vec3 v_tangent;
out vec3 v_up;
out vec2 v_tex;
invariant gl_Position;  // the same depth as the depth pre-pass's (renderer.cc)
void main() {
  v_position = a_position;
  v_normal = a_normal;
  v_tangent = a_tangent;
  v_up = a_up;
  v_tex = a_tex;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
)glsl";
  return kSource;
}

std::string SceneFragmentShader(int mode, bool specular) {
  static const std::string kBody = std::string(R"glsl(
in vec3 v_position;
in vec3 v_normal;
in vec3 v_tangent;
in vec3 v_up;
in vec2 v_tex;
out vec4 o_color;

uniform sampler2D u_albedo;
uniform sampler2DArrayShadow u_shadow_maps;
const int kMode = MODE;           // 0 texture, 1 diffuse, 2 bump, 3 relief, 4 relief-shadow
uniform float u_shininess;
uniform float u_specular_strength;
uniform float u_ambient;
uniform bool u_linear;
uniform bool u_orthographic;
uniform vec3 u_eye;
uniform vec3 u_view_direction;    // orthographic
uniform vec2 u_texels_per_unit;   // texture texels per world unit of Vertex::tex
uniform int u_light_count;
uniform vec4 u_lights[4];         // xyz: direction towards the light (w 0) or position (w 1)
uniform vec3 u_light_colors[4];
uniform float u_light_reference2[4];  // point lights: |position|^2, so f_att = 1 at the origin
uniform mat4 u_shadow_matrices[4];    // world -> shadow map [0, 1]^3
uniform float u_shadow_texel;         // one shadow-map texel in map coordinates
uniform float u_shadow_normal_offset; // world units along the normal before the lookup
uniform float u_relief_scale;
)glsl") + ReliefMappingGlsl() + R"glsl(
// The tangent frame: T along texture x, U along texture y (up), N the unit normal.
vec3 T;
vec3 U;
vec3 N;
vec3 Tn;
vec3 Un;
float g_world_per_texel;

// A world direction in texel units: sideways along the texture and up along N.
vec3 ToTexel(vec3 d) {
  float c = dot(d, N);
  vec3 flat_d = d - c * N;
  float tt = dot(T, T), tu = dot(T, U), uu = dot(U, U);
  float det = max(tt * uu - tu * tu, 1e-20);
  float a = (dot(flat_d, T) * uu - dot(flat_d, U) * tu) / det;
  float b = (dot(flat_d, U) * tt - dot(flat_d, T) * tu) / det;
  return vec3(a * u_texels_per_unit.x, b * u_texels_per_unit.y, c / g_world_per_texel);
}

// The normalmap's normal (x right, y up on the map) at p, turned with the sample, in world space.
// A relief scaled by s has normals (-s h_x, -s h_y, 1): x and y scale with it.
vec3 MapNormal(vec2 p) {
  vec3 n = textureLod(u_normalmap, MapCoord(p), g_lod).rgb * 2.0 - 1.0;
  n.xy = transpose(u_unrotate) * n.xy * u_relief_scale;
  if (dot(n, n) < 1e-8) n = vec3(0.0, 0.0, 1.0);
  n = normalize(n);
  return normalize(n.x * Tn + n.y * Un + n.z * N);
}

// Williams 1978: the fraction of the light's depth map around p that does not occlude it, from
// four taps half a texel apart, each compared and filtered 2 x 2 by the hardware (percentage
// closer filtering over 3 x 3 texels).
float SceneShadow(int i, vec3 p) {
  vec4 q = u_shadow_matrices[i] * vec4(p + N * u_shadow_normal_offset, 1.0);
  vec3 c = q.xyz / q.w;
  if (c.z >= 1.0 || any(lessThan(c.xy, vec2(0.0))) || any(greaterThan(c.xy, vec2(1.0)))) return 1.0;
  float sum = 0.0;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x)
      sum += texture(u_shadow_maps, vec4(c.xy + (vec2(x, y) - 0.5) * u_shadow_texel, float(i), c.z));
  return 0.25 * sum;
}

vec3 EncodeSrgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
  T = v_tangent;
  U = v_up;
  N = normalize(v_normal);
  if (!gl_FrontFacing) {  // the other side of an open surface: a right-handed frame facing us
    N = -N;
    U = -U;
  }
  Tn = normalize(T - dot(T, N) * N);
  Un = cross(N, Tn);
  g_world_per_texel = sqrt(length(cross(T, U)) / (u_texels_per_unit.x * u_texels_per_unit.y));
  vec2 p0 = v_tex * u_texels_per_unit;
  vec2 dx = dFdx(p0), dy = dFdy(p0);  // texels per pixel
  g_lod = max(0.5 * log2(max(dot(dx, dx), dot(dy, dy))), 0.0);
  g_march_lod = floor(g_lod + 0.5);
  vec3 d = u_orthographic ? u_view_direction : normalize(v_position - u_eye);

  vec2 p = p0;
  float depth = 0.0;
  if (kMode >= 3) {
    vec3 r = ToTexel(d);
    // Rays at grazing angles (and past the silhouette of the interpolated normal) are limited to
    // 20 texels sideways per texel of depth.
    float down = max(-r.z, 0.05 * length(r.xy) + 1e-6);
    vec3 hit = ReliefIntersect(p0, r.xy / down);
    p = hit.xy;
    depth = hit.z;
  }
  vec4 albedo = textureLod(u_albedo, MapCoord(p), g_lod);
  vec3 color;
  if (kMode == 0) {
    color = albedo.rgb;
  } else {
    vec3 n = kMode >= 2 ? MapNormal(p) : N;
    color = u_ambient * albedo.rgb;
    for (int i = 0; i < u_light_count; ++i) {
      vec3 l;
      float attenuation = 1.0;
      if (u_lights[i].w > 0.5) {
        vec3 to_light = u_lights[i].xyz - v_position;
        float distance2 = max(dot(to_light, to_light), 1e-8);
        l = to_light * inversesqrt(distance2);
        attenuation = u_light_reference2[i] / distance2;
      } else {
        l = normalize(u_lights[i].xyz);
      }
      if (dot(N, l) <= 0.0) continue;  // behind the macro-surface: no light reaches it
      float visibility = 1.0;
      if (kMode >= 3) {
        vec3 lt = ToTexel(l);
        visibility = lt.z > 0.0 ? ReliefVisibility(p, depth, lt.xy / lt.z) : 0.0;
      }
      if (kMode == 4 && visibility > 0.0) visibility *= SceneShadow(i, v_position);
      vec3 shade = albedo.rgb * max(dot(n, l), 0.0);
      if (SPECULAR) {
        vec3 r = reflect(-l, n);
        shade += u_specular_strength * albedo.a * pow(max(dot(r, -d), 0.0), u_shininess);
      }
      color += u_light_colors[i] * (attenuation * visibility) * shade;
    }
  }
  o_color = vec4(u_linear ? clamp(color, 0.0, 1.0) : EncodeSrgb(color), 1.0);
}
)glsl";
  // Compile-time mode: the driver drops what a mode does not use (llvmpipe runs uniform branches
  // as masks, so one program for every mode costs the relief loops' set-up in every mode).
  return "#version 330 core\n#define MODE " + std::to_string(mode) + "\n#define SPECULAR " +
         (specular ? "true" : "false") + "\n" + kBody;
}

const std::string& DepthVertexShader() {
  static const std::string kSource = R"glsl(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_view_projection;
invariant gl_Position;
void main() { gl_Position = u_view_projection * vec4(a_position, 1.0); }
)glsl";
  return kSource;
}

const std::string& DepthFragmentShader() {
  static const std::string kSource = R"glsl(#version 330 core
void main() {}
)glsl";
  return kSource;
}

}  // namespace textile::render
