#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace textile {

// The 3D surface representation of a sample (docs/design.md, "The surface"), on its pixel grid,
// image row order. Frame: x right, y up, z towards the camera (DiLiGenT). Outside the mask normal,
// p, q, g and height are zero.
struct Surface {
  std::string id;
  cv::Mat albedo;    // CV_32FC3, linear R, G, B
  cv::Mat normal;    // CV_32FC3 (n_x, n_y, n_z), unit inside the mask
  cv::Mat p;         // CV_32FC1, -n_x / n_z  (dh/dx, x to the right)
  cv::Mat q;         // CV_32FC1, -n_y / n_z  (dh/dy, y up)
  cv::Mat gradient;  // CV_32FC1, g = sqrt(p^2 + q^2)
  cv::Mat height;    // CV_32FC1, pixel units
  cv::Mat mask;      // CV_8UC1, 255 inside
  bool has_geometry = false;  // false for albedo-only samples: normal/p/q/gradient/height empty

  int width() const { return albedo.cols; }
  int height_px() const { return albedo.rows; }
};

// Gradient fields from unit normals (docs/design.md, "The surface"): p = -n_x/n_z, q = -n_y/n_z,
// g = |(p, q)|; zero outside the mask and where n_z <= 0, each slope clamped to ±kMaxSlope. The one
// derivation every tool uses (reconstruction, the surface reader, the store export), so p, q and g
// computed from the same normals and mask are the same bytes everywhere.
void NormalsToGradients(const cv::Mat& normal, const cv::Mat& mask, cv::Mat* p, cv::Mat* q,
                        cv::Mat* g);
inline constexpr float kMaxSlope = 20.f;

}  // namespace textile
