#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "indexer/calibration/sphere.h"

namespace textile::calibration {

// The specular highlight of one light on a mirror sphere.
struct Highlight {
  double x = 0, y = 0;       // sub-pixel centroid (pixels), weighted by luma above the blob level
  double peak = 0;           // brightest luma on the sphere, of full scale
  double median = 0;         // median luma on the sphere
  int pixels = 0;            // the blob's area
  int saturated_pixels = 0;  // blob pixels with a channel at the sensor's full scale
  double spread_px = 0;      // RMS distance of the blob's weight from the centroid
  std::string refused;       // empty when accepted; else why the image gives no direction
};

struct HighlightOptions {
  double blob_level = 0.5;            // the blob: luma above this share of the peak
  double min_contrast = 4;            // the peak must exceed the sphere's median this many times
  double min_peak = 0.05;             // and this share of full scale
  double max_blob_fraction = 0.01;    // of the sphere's area: larger is no point-like light
  double second_blob_fraction = 0.2;  // another blob with this share of the first's weight
  double rim = 0.97;                  // searched within this share of the radius
};

// Finds the highlight of `image` (CV_32FC3 linear RGB) on `sphere`: the 8-connected blob of
// pixels above blob_level x peak holding most weight, its luma-weighted centroid. Refused (the
// cause in `refused`, naming the figures) when there is no highlight (peak too dim or too close
// to the sphere's median), two highlights (a second blob of comparable weight: another light or a
// reflection in the room), or a blob too large (a diffuse or very near light, or overexposure).
Highlight FindHighlight(const cv::Mat& image, const Circle& sphere,
                        const HighlightOptions& options = {});

// The light a mirror reflects toward the orthographic camera v = (0, 0, 1) at a point of normal
// n: L = 2 (n . v) n - v (the law of reflection), a unit vector for unit n.
cv::Vec3d MirrorLightDirection(const cv::Vec3d& normal);

}  // namespace textile::calibration
