#include "render/camera.h"

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace textile::render {

CameraView MakeCameraView(const CameraSpec& spec, int width, int height, glm::dvec2 plane_size) {
  CameraView c;
  const double aspect = static_cast<double>(width) / height;
  if (spec.top) {
    c.orthographic = true;
    c.eye = {0, 0, 2};
    c.forward = {0, 0, -1};
    c.right = {1, 0, 0};
    c.up = {0, 1, 0};
    c.ortho_half_size = plane_size / 2.0;
    c.view = glm::lookAt(c.eye, glm::dvec3(0), c.up);
    c.projection = glm::ortho(-c.ortho_half_size.x, c.ortho_half_size.x, -c.ortho_half_size.y,
                              c.ortho_half_size.y, 0.5, 3.5);
    return c;
  }
  const double az = glm::radians(spec.azimuth_deg), el = glm::radians(spec.elevation_deg);
  c.eye = spec.distance * glm::dvec3(std::cos(el) * std::sin(az), -std::cos(el) * std::cos(az),
                                     std::sin(el));
  c.forward = -glm::normalize(c.eye);
  // d(eye)/d(elevation): perpendicular to the view, +z at the horizon and well defined overhead.
  c.up = glm::dvec3(-std::sin(el) * std::sin(az), std::sin(el) * std::cos(az), std::cos(el));
  c.right = glm::cross(c.forward, c.up);
  c.view = glm::lookAt(c.eye, glm::dvec3(0), c.up);
  const double near_plane = std::max(spec.distance - 1.05, 0.01), far_plane = spec.distance + 1.05;
  c.tan_half_fov = std::tan(glm::radians(spec.fov_deg) / 2);
  c.projection = glm::perspective(glm::radians(spec.fov_deg), aspect, near_plane, far_plane);
  return c;
}

void CameraView::PixelRay(double x, double y, int width, int height, glm::dvec3* origin,
                          glm::dvec3* direction) const {
  // Normalised device coordinates of the pixel centre, +y up.
  const double nx = 2 * (x + 0.5) / width - 1, ny = 1 - 2 * (y + 0.5) / height;
  if (orthographic) {
    *origin = eye + right * (nx * ortho_half_size.x) + up * (ny * ortho_half_size.y);
    *direction = forward;
    return;
  }
  const double aspect = static_cast<double>(width) / height;
  *origin = eye;
  *direction = glm::normalize(forward + right * (nx * tan_half_fov * aspect) + up * (ny * tan_half_fov));
}

}  // namespace textile::render
