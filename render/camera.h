#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace textile::render {

// The camera of a request (`--camera`): an orbit around the origin, or the exact top view
// of the plane.
struct CameraSpec {
  bool top = false;
  double azimuth_deg = 30;    // 0: from -y; counter-clockwise seen from +z
  double elevation_deg = 35;  // 90: from +z
  double distance = 3.2;      // from the origin; every geometry fits the unit sphere
  double fov_deg = 40;        // vertical; frames the unit sphere from the default distance
};

// View and projection for an image of width x height pixels. The top view is orthographic from
// +z over exactly the plane's extent (`plane_size`), image up = +y, so with an image of the
// map's size each pixel centre falls on a texel centre.
struct CameraView {
  glm::dmat4 view;
  glm::dmat4 projection;
  glm::dvec3 eye;
  glm::dvec3 forward;  // unit, towards the scene
  glm::dvec3 right;
  glm::dvec3 up;
  bool orthographic = false;
  glm::dvec2 ortho_half_size{1, 1};  // half width and height of the orthographic view
  double tan_half_fov = 0;

  // The ray through the centre of pixel (x, y), row 0 at the top of the image.
  void PixelRay(double x, double y, int width, int height, glm::dvec3* origin,
                glm::dvec3* direction) const;
};

CameraView MakeCameraView(const CameraSpec& spec, int width, int height, glm::dvec2 plane_size);

}  // namespace textile::render
