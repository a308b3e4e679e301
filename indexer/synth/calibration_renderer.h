#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "indexer/synth/lights.h"

// Calibration captures of a photometric-stereo rig, rendered with their ground truth: a mirror
// (chrome) sphere whose highlights give the light directions and a matte white sphere whose
// shading gives the intensities, under the lights of a catalogue (textile-calibrate reads them).
namespace textile::synth {

struct SphereScene {
  int width = 512, height = 512;
  double cx = 256, cy = 256, radius = 200;  // pixels; pixel centres at integer coordinates
  // Each light is a disc of this angular radius as the sphere sees it (an LED with a diffuser
  // at a distance); the mirror reflects light_radiance x its intensity from it (over 1: the
  // highlight saturates, as on a real rig) and the room's constant `environment` elsewhere.
  double light_radius_deg = 1.5;
  double light_radiance = 6;
  double environment = 0.08;
  double matte_albedo = 0.7;  // the matte sphere's grey albedo: I_c = a E_c max(n . l, 0)
  double noise_sigma = 0;     // Gaussian sensor noise, fraction of full scale
  std::uint64_t noise_seed = 0;
  int supersampling = 4;      // sub-samples per pixel and axis where the image changes fast
};

// One image per light (CV_32FC3 linear RGB in [0, 1], orthographic camera along -z): the mirror
// reflects the light where 2 (n . v) n - v falls within the light's disc.
std::vector<cv::Mat> RenderChromeSphere(const std::vector<Light>& lights, const SphereScene& scene);
// The same scene with a Lambertian sphere (no ambient term, so the shading is E max(n . l, 0)).
std::vector<cv::Mat> RenderMatteSphere(const std::vector<Light>& lights, const SphereScene& scene);
// CV_8UC1, 255 at pixel centres inside the sphere's circle.
cv::Mat SphereMask(const SphereScene& scene);

// Writes DIR/chrome and DIR/matte (each filenames.txt, 001.png ... as 16-bit RGB, mask.png) and
// the ground truth beside them: DIR/light_directions.txt, DIR/light_intensities.txt (the
// lights as given) and DIR/scene.json (the sphere's circle and the scene's parameters). Throws
// std::runtime_error when a file cannot be written.
void WriteCalibrationCaptures(const std::filesystem::path& dir, const std::vector<Light>& lights,
                              const SphereScene& scene);

}  // namespace textile::synth
