#include "render/scene.h"

#include <sstream>

namespace textile::render {

std::string SceneKey(const Scene& s) {
  std::ostringstream key;
  key.precision(17);
  key << kGeometryNames.Name(s.geometry) << '|' << s.camera.top << ',' << s.camera.azimuth_deg << ','
      << s.camera.elevation_deg << ',' << s.camera.distance << ',' << s.camera.fov_deg << '|';
  for (const SceneLight& l : s.lights)
    key << l.point << ',' << l.vector.x << ',' << l.vector.y << ',' << l.vector.z << ','
        << l.color.x << ',' << l.color.y << ',' << l.color.z << ';';
  key << '|' << kShadingModeNames.Name(s.mode) << '|' << s.specular << ',' << s.shininess << ','
      << s.specular_strength << ',' << s.ambient << '|' << s.tiling << ',' << s.relief_scale << ','
      << s.rotation_deg << '|' << s.steps.steps_per_texel << ',' << s.steps.min_steps << ','
      << s.steps.max_steps << ',' << s.steps.binary_steps << '|' << s.background.r << ','
      << s.background.g << ',' << s.background.b << ',' << s.background.a << '|' << s.linear
      << '|' << s.width << 'x' << s.height << ',' << s.samples << ',' << s.shadow_map_size << ','
      << s.tessellation_tolerance_px;
  return key.str();
}

}  // namespace textile::render
