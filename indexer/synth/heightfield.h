#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "indexer/synth/textile_spec.h"
#include "indexer/synth/weave_pattern.h"

namespace textile::synth {

// Ground truth of one synthetic capture on its pixel grid, image row order (row 0 at the top),
// DiLiGenT frame: x right, y up, z towards the camera.
struct GroundTruth {
  cv::Mat height;         // CV_32FC1, pixel units
  cv::Mat normal;         // CV_32FC3 (n_x, n_y, n_z) = normalize(-p, -q, 1), unit
  cv::Mat albedo;         // CV_32FC3, linear R, G, B
  cv::Mat p;              // CV_32FC1, dh/dx (x right)
  cv::Mat q;              // CV_32FC1, dh/dy (y up, i.e. -dh/drow)
  bool periodic = false;  // the tile repeats exactly (rotation 0, size a multiple of the repeat)
  double rotation_deg = 0;
};

// A woven surface as a continuous function of textile coordinates (u, v) in pixels: yarns are
// tubes with a cos^e cross-section whose centre lines undulate between +crimp and -crimp over
// and under the crossing yarns as the weave matrix says (the geometric yarn model of Peirce,
// "The geometry of cloth structure", 1937, simplified to cosine crimp), with fibre-twist
// ripples and per-yarn jitter. Warp and weft are merged by a C1 smooth maximum (Quilez's
// polynomial smin) so the height has no creases at yarn boundaries a pixel grid cannot resolve.
class WovenSurface {
 public:
  explicit WovenSurface(const TextileSpec& spec);

  // Height (px) at (u, v); u along the weft (x at rotation 0), v along the warp (y up).
  double Height(double u, double v) const;
  // Height and linear RGB albedo at (u, v).
  double Evaluate(double u, double v, cv::Vec3d* albedo) const;

  const TextileSpec& spec() const { return spec_; }

 private:
  struct Yarn {
    double offset;      // centre shift, px
    double half_width;  // px
    double thickness;   // px
    double phase;       // twist ripple phase, radians
    double dye;         // relative brightness change
  };
  struct Layer {
    double height;  // top of the layer at this point, -inf when outside every yarn
    double across;  // -1..1 across the yarn that is on top
    int yarn;       // its index
  };
  // The highest warp (or weft) tube at a point; `along` is the coordinate along the yarns,
  // `across` the one across them.
  // The topmost tube of one yarn family at a point: warp (across = u, along = v) or weft
  // (across = v, along = u).
  Layer YarnLayer(double across, double along, bool warp) const;
  double Crimp(int end, int pick_coord_floor, double frac, bool warp) const;
  double Streak(int yarn, double across, double along, bool warp) const;

  TextileSpec spec_;
  WeavePattern pattern_;
  std::vector<Yarn> warps_;  // one cycle of per-end irregularities
  std::vector<Yarn> wefts_;
  double crimp_px_;
  double floor_height_;
  double blend_px_;
  cv::Vec3d floor_albedo_;
  double twist_tan_;
  int warp_along_period_;
  int weft_along_period_;
};

struct SurfaceOptions {
  // Sub-samples per pixel along each axis: heights, gradients and albedo are box-averaged over
  // them (an area-sampling camera), so the maps are anti-aliased at any rotation.
  int supersampling = 2;
  // Standard deviation (px) of the camera's Gaussian point-spread function, applied before the
  // pixel's area integration. It removes detail finer than the pixel grid can carry, so
  // central differences of height_gt agree with normal_gt; 0 turns it off.
  double psf_sigma = 0.7;
  // Step for the central differences that give the gradient of the continuous surface (px).
  double gradient_step = 1e-3;
};

// Samples the textile rotated counter-clockwise by `rotation_deg` (x right, y up) about the
// image centre: pixel (row, col) sees the textile at R(-theta) (col + 0.5 - W/2, H/2 - row - 0.5),
// so a rotation is a fresh evaluation, never a resampling. Heights, gradients and albedo pass
// through the same camera filter (Gaussian PSF, then pixel-area average of sub-samples), and
// normals come from the filtered analytic gradient: n = normalize(-p, -q, 1).
GroundTruth GenerateSurface(const TextileSpec& spec, int width, int height, double rotation_deg,
                            const SurfaceOptions& options = {});

}  // namespace textile::synth
