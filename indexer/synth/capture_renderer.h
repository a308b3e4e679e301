#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "indexer/core/enum_names.h"
#include "indexer/synth/heightfield.h"
#include "indexer/synth/lights.h"

namespace textile::synth {

enum class SpecularModel {
  kBlinnPhong,       // k_s (n . h)^shininess (Blinn 1977)
  kTorranceSparrow,  // k_s D G F / (4 (n . v)) with a Beckmann D (Torrance & Sparrow 1967,
                     // in Cook & Torrance's form), Schlick F with F0 = 1 at normal incidence
};

// Parse also accepts "blinn_phong", "phong", "torrance_sparrow" and "cook-torrance".
inline constexpr auto kSpecularModelNames = MakeEnumNames<SpecularModel>(
    "specular model",
    {{SpecularModel::kBlinnPhong, "blinn-phong"},
     {SpecularModel::kTorranceSparrow, "torrance-sparrow"}},
    {{SpecularModel::kBlinnPhong, "blinn_phong"},
     {SpecularModel::kBlinnPhong, "phong"},
     {SpecularModel::kTorranceSparrow, "torrance_sparrow"},
     {SpecularModel::kTorranceSparrow, "cook-torrance"}});
SpecularModel ParseSpecularModel(const std::string& name);  // kSpecularModelNames; throws
std::string ToString(SpecularModel model);

struct RenderOptions {
  bool cast_shadows = true;
  // A ray only counts as blocked when the surface rises this far (px) above it, so the bilinear
  // height between pixels does not shadow a lit slope.
  double shadow_bias = 0.05;
  double shadow_step = 0.5;  // ray-march step along the image plane (px)
  double specular = 0;       // k_s; 0 turns the lobe off (the default: Lambertian only)
  SpecularModel specular_model = SpecularModel::kBlinnPhong;
  double shininess = 40;    // Blinn-Phong exponent
  double roughness = 0.3;   // Beckmann RMS slope for Torrance-Sparrow
  double albedo_scale = 1;  // multiplies k_d, so bright yarns need not saturate
  double noise_sigma = 0;   // Gaussian read noise, fraction of full scale
  double full_well = 0;     // shot noise: electrons at full scale (0: none); var = I / full_well
  std::uint64_t noise_seed = 0;
};

struct RenderStats {
  std::vector<double> saturated_fraction;  // per image: pixels with a channel clipped at 1
  std::vector<double> shadowed_fraction;   // per image: pixels in a cast shadow
  double max_saturated_fraction() const;
};

// Cast-shadow visibility of a light over a heightfield (CV_8UC1: 255 lit, 0 shadowed): march
// from each pixel centre towards (l_x, -l_y) in (col, row) coordinates, the ray rising
// l_z / |l_xy| per pixel, and mark the pixel shadowed when the bilinear height ever exceeds the
// ray by more than `bias`. Wraps at the borders of periodic tiles; elsewhere rays leave the
// image unblocked. A light on the camera axis casts no shadows.
cv::Mat CastShadowVisibility(const cv::Mat& height, const cv::Vec3d& light_direction, bool periodic,
                             double bias = 0.05, double step = 0.5);

// Renders one image per light (CV_32FC3, linear R, G, B, clipped to [0, 1]):
//   I_c = s k_d,c E_c max(0, n . l) V + k_s E_c S(n, l, v) V + noise,
// with s = albedo_scale, V the cast-shadow visibility (1 when off), v = (0, 0, 1) the
// orthographic camera, Gaussian noise of sigma noise_sigma plus shot noise (the
// Lambertian model of photometric stereo, Woodham 1980, with its failure cases switchable).
// Deterministic for a given noise_seed; `stats` (optional) receives clipping and shadow fractions.
std::vector<cv::Mat> RenderCaptures(const GroundTruth& truth, const std::vector<Light>& lights,
                                    const RenderOptions& options, RenderStats* stats = nullptr);

}  // namespace textile::synth
