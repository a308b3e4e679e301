#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "indexer/calibration/calibration_capture.h"
#include "indexer/calibration/highlight.h"
#include "indexer/calibration/sphere.h"

namespace textile::calibration {

// What one light's calibration images gave.
struct LightCalibration {
  std::string filename;    // the mirror sphere's image
  Highlight highlight;
  cv::Vec3d direction{0, 0, 0};  // unit, DiLiGenT's frame; set when accepted
  // With a matte target: RGB intensity (relative, see CalibrateLights), the Lambertian fit's
  // RMS residual relative to its mean prediction, and the pixels fitted.
  cv::Vec3d intensity{0, 0, 0};
  double fit_residual = 0;
  int matte_pixels = 0;
  std::string refused;  // empty when accepted; else the cause (highlight or matte)
  bool accepted() const { return refused.empty(); }
};

struct CalibrationOptions {
  HighlightOptions highlight;
  bool matte_card = false;         // the matte target is a flat card facing the camera
  double min_matte_shading = 0.1;  // matte pixels fitted only where n . l exceeds this
  double matte_rim = 0.95;         // matte sphere pixels within this share of its radius
};

struct Calibration {
  Circle chrome;                   // the mirror sphere
  Circle matte;                    // the matte sphere (unset for a card or without one)
  bool chrome_mask_given = false;  // mask.png was given (else found in the images)
  bool has_intensities = false;    // a matte target was given
  std::vector<LightCalibration> lights;
  int refused() const;
};

// Light directions from the mirror sphere: per image the highlight (FindHighlight), the sphere's
// normal n under it (SphereNormal) and L = 2 (n . v) n - v (MirrorLightDirection). With a matte
// target, per light with an accepted direction the intensity: the least-squares fit of
// I_c = k_c max(n . L, 0) over the target's lit, unsaturated pixels (a matte sphere's normals from
// its own circle; a card's n = (0, 0, 1)), per channel; then scaled so that the mean over the
// accepted lights and the three channels is 1 (relative RGB, the card taken as white).
// The sphere's circle comes from the capture's mask.png, or FindSphereMask without one.
// Throws CalibrationError for a capture that gives nothing (the sphere not found or cut by the
// frame, the matte capture's image count differing); a bad image refuses only its light.
Calibration CalibrateLights(const CalibrationCapture& chrome, const CalibrationCapture* matte,
                            const CalibrationOptions& options = {});

}  // namespace textile::calibration
