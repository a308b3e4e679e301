#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace textile::calibration {

// A sphere's outline in the image: pixel coordinates (x right, y down, pixel centres at
// integers), radius in pixels.
struct Circle {
  double cx = 0, cy = 0, radius = 0;
  double residual_px = 0;  // RMS departure of the outline's pixels from one circle
};

// The circle of a sphere's mask (CV_8UC1, nonzero inside; its largest connected region): centre
// the region's centroid and radius sqrt(area / pi), both unbiased for a disc sampled at pixel
// centres (sub-pixel from the whole area, not the outline). Throws CalibrationError, `what`
// naming the capture, when the mask is empty, touches the image border (the sphere is cut by the
// frame, so its centroid is not its centre) or is no circle (outline residual over
// max(1.5 px, 3 % of the radius)).
Circle FitSphereCircle(const cv::Mat& mask, const std::string& what);

enum class SphereSurface { kMirror, kMatte };

// The sphere's mask found in the images themselves when no mask.png is given, against a darker
// background: per pixel over the lights the median for a mirror sphere (the room it reflects,
// without the highlights) or the maximum for a matte one (lit by some light almost everywhere),
// then a threshold a quarter of the way from the background's to the sphere's mean level (the
// classes of Otsu's threshold), a 3x3 opening, the largest outer contour, filled. CV_8UC1.
cv::Mat FindSphereMask(const std::vector<cv::Mat>& images, SphereSurface surface);

// The sphere's unit normal at image point (x, y) in DiLiGenT's frame (x right, y up, z toward
// the orthographic camera): ((x - cx) / r, -(y - cy) / r, sqrt(1 - ...)); z = 0 outside.
cv::Vec3d SphereNormal(const Circle& circle, double x, double y);

}  // namespace textile::calibration
