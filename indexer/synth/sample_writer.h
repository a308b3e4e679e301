#pragma once

#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "indexer/synth/capture_renderer.h"
#include "indexer/synth/heightfield.h"
#include "indexer/synth/lights.h"

namespace textile::synth {

// Writes one sample directory in DiLiGenT format (docs/formats.md, "Captures") that
// io::ReadPhotometricSample reads back, the captures through io::WritePhotometricSample:
//   filenames.txt, light_directions.txt (unit), light_intensities.txt, mask.png (8-bit, all 255),
//   001.png ... (16-bit RGB PNG, one per light, from `images`: CV_32FC3 linear RGB in [0, 1]),
//   normal_gt.npy (H x W x 3), albedo_gt.npy (H x W x 3, R, G, B, times options.albedo_scale so
//   that I = albedo_gt E max(0, n . l) holds for the written images), height_gt.npy (H x W, px),
//   synth.json: `parameters` plus the lights and render options, for reproducibility.
// Creates the directory; overwrites files of the same names. Throws std::runtime_error when a
// file cannot be written.
void WriteSample(const std::filesystem::path& dir, const GroundTruth& truth,
                 const std::vector<Light>& lights, const std::vector<cv::Mat>& images,
                 const RenderOptions& options, const nlohmann::json& parameters);

nlohmann::json ToJson(const RenderOptions& options);
nlohmann::json ToJson(const std::vector<Light>& lights);

}  // namespace textile::synth
