#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace textile::synth {

// One light of a photometric capture: a distant source (DiLiGenT frame, unit direction towards
// the light, z towards the camera) with an RGB intensity E (1 = nominal).
struct Light {
  cv::Vec3d direction{0, 0, 1};
  cv::Vec3d intensity{1, 1, 1};
};

// l = (cos t sin s, sin t sin s, cos s), tilt t and slant s in degrees (docs/design.md,
// "Photometric stereo and integration"). Throws std::invalid_argument unless 0 < slant < 90.
Light LightFromTiltSlant(double tilt_deg, double slant_deg);

// A unit light from any vector; throws std::invalid_argument for a zero or non-finite vector or
// one that does not point above the surface (z <= 0).
Light LightFromVector(const cv::Vec3d& v);

// `count` lights evenly spaced in tilt (starting at `first_tilt_deg`) at one slant: the usual
// photometric-stereo ring. count >= 1; three or more give a solvable light matrix.
std::vector<Light> RingLights(int count, double slant_deg, double first_tilt_deg = 0);

// "t,s;t,s;..." (degrees) -> lights. Throws std::invalid_argument naming the bad entry.
std::vector<Light> ParseTiltSlantList(const std::string& text);
// "x,y,z;x,y,z;..." -> lights (normalised). Throws std::invalid_argument naming the bad entry.
std::vector<Light> ParseLightVectors(const std::string& text);

// Reads a DiLiGenT light_directions.txt (one "x y z" per line); when a light_intensities.txt
// lies beside it with as many lines, the intensities are taken from it. Throws
// std::invalid_argument naming the file and line.
std::vector<Light> ReadLightFile(const std::filesystem::path& path);

// Replaces every light's intensity by an RGB triple drawn uniformly from [lo, hi] per channel,
// as an uncalibrated LED ring would give.
void RandomiseIntensities(std::vector<Light>* lights, cv::RNG* rng, double lo = 0.8,
                          double hi = 1.2);

}  // namespace textile::synth
