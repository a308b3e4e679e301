#include "indexer/synth/sample_writer.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "indexer/core/photometric_sample.h"
#include "indexer/io/diligent_format.h"
#include "indexer/io/npy.h"

namespace textile::synth {
namespace fs = std::filesystem;
namespace {

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

nlohmann::json ToJson(const RenderOptions& o) {
  return {
      {"cast_shadows", o.cast_shadows},
      {"shadow_bias", o.shadow_bias},
      {"shadow_step", o.shadow_step},
      {"specular", o.specular},
      {"specular_model", ToString(o.specular_model)},
      {"shininess", o.shininess},
      {"roughness", o.roughness},
      {"albedo_scale", o.albedo_scale},
      {"noise_sigma", o.noise_sigma},
      {"full_well", o.full_well},
      {"noise_seed", o.noise_seed},
  };
}

nlohmann::json ToJson(const std::vector<Light>& lights) {
  nlohmann::json out = nlohmann::json::array();
  for (const Light& l : lights) {
    const cv::Vec3d d = l.direction / cv::norm(l.direction);
    out.push_back({{"direction", {d[0], d[1], d[2]}},
                   {"intensity", {l.intensity[0], l.intensity[1], l.intensity[2]}},
                   {"tilt_deg", std::atan2(d[1], d[0]) * 180 / std::numbers::pi},
                   {"slant_deg", std::acos(std::clamp(d[2], -1.0, 1.0)) * 180 / std::numbers::pi}});
  }
  return out;
}

void WriteSample(const fs::path& dir, const GroundTruth& truth, const std::vector<Light>& lights,
                 const std::vector<cv::Mat>& images, const RenderOptions& options,
                 const nlohmann::json& parameters) {
  if (images.size() != lights.size() || images.empty())
    throw std::invalid_argument("WriteSample: need one image per light");
  // The captures through the one DiLiGenT writer; names 001.png, ... (at least three digits).
  PhotometricSample capture;
  capture.id = dir.filename().string();
  capture.images = images;
  capture.mask = cv::Mat(images[0].size(), CV_8UC1, cv::Scalar(255));
  const int digits = std::max(3, static_cast<int>(std::to_string(images.size()).size()));
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string number = std::to_string(i + 1);
    capture.filenames.push_back(std::string(digits - number.size(), '0') + number + ".png");
    capture.light_directions.push_back(lights[i].direction / cv::norm(lights[i].direction));
    capture.light_intensities.push_back(lights[i].intensity);
  }
  io::WritePhotometricSample(dir, capture);
  io::WriteNpy(dir / "normal_gt.npy", truth.normal);
  cv::Mat albedo = truth.albedo * options.albedo_scale;
  io::WriteNpy(dir / "albedo_gt.npy", albedo);
  io::WriteNpy(dir / "height_gt.npy", truth.height);

  nlohmann::json meta = parameters;
  meta["lights"] = ToJson(lights);
  meta["render"] = ToJson(options);
  meta["width"] = images[0].cols;
  meta["height"] = images[0].rows;
  meta["periodic"] = truth.periodic;
  meta["rotation_deg"] = truth.rotation_deg;
  WriteText(dir / "synth.json", meta.dump(2) + "\n");
}

}  // namespace textile::synth
