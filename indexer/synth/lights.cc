#include "indexer/synth/lights.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "indexer/core/parse_number.h"
#include "indexer/core/sample_error.h"
#include "indexer/io/diligent_format.h"

namespace textile::synth {
namespace fs = std::filesystem;
namespace {

// Shortest readable form of a number for messages ("90", "0.5").
std::string Num(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// Parses exactly `n` comma-separated numbers.
std::vector<double> Numbers(const std::string& entry, size_t n, const std::string& what) {
  std::vector<double> values;
  for (const std::string& field : SplitFields(entry, ',')) {
    const std::optional<double> v = ParseFiniteDouble(field);
    if (!v) throw std::invalid_argument(what + " '" + entry + "': '" + field + "' is not a number");
    values.push_back(*v);
  }
  if (values.size() != n)
    throw std::invalid_argument(what + " '" + entry + "': expected " + std::to_string(n) +
                                " comma-separated numbers");
  return values;
}

}  // namespace

Light LightFromTiltSlant(double tilt_deg, double slant_deg) {
  if (!(slant_deg > 0 && slant_deg < 90))
    throw std::invalid_argument("slant " + Num(slant_deg) +
                                " deg is outside (0, 90): the light must be above the surface "
                                "and off the camera axis");
  if (!std::isfinite(tilt_deg)) throw std::invalid_argument("tilt is not finite");
  const double t = tilt_deg * std::numbers::pi / 180, s = slant_deg * std::numbers::pi / 180;
  Light light;
  light.direction = cv::Vec3d(std::cos(t) * std::sin(s), std::sin(t) * std::sin(s), std::cos(s));
  return light;
}

Light LightFromVector(const cv::Vec3d& v) {
  const double norm = cv::norm(v);
  if (!std::isfinite(norm) || !(norm > 1e-12))
    throw std::invalid_argument("light vector (" + Num(v[0]) + ", " + Num(v[1]) + ", " + Num(v[2]) +
                                ") is zero or not finite");
  if (!(v[2] > 0))
    throw std::invalid_argument("light vector (" + Num(v[0]) + ", " + Num(v[1]) + ", " + Num(v[2]) +
                                ") does not point above the surface (z <= 0)");
  Light light;
  light.direction = v / norm;
  return light;
}

std::vector<Light> RingLights(int count, double slant_deg, double first_tilt_deg) {
  if (count < 1) throw std::invalid_argument("light count must be at least 1");
  std::vector<Light> lights;
  for (int i = 0; i < count; ++i)
    lights.push_back(LightFromTiltSlant(first_tilt_deg + 360.0 * i / count, slant_deg));
  return lights;
}

std::vector<Light> ParseTiltSlantList(const std::string& text) {
  std::vector<Light> lights;
  for (const std::string& entry : SplitFields(text, ';')) {
    const std::vector<double> ts = Numbers(entry, 2, "tilt,slant");
    lights.push_back(LightFromTiltSlant(ts[0], ts[1]));
  }
  if (lights.empty()) throw std::invalid_argument("no lights in tilt/slant list '" + text + "'");
  return lights;
}

std::vector<Light> ParseLightVectors(const std::string& text) {
  std::vector<Light> lights;
  for (const std::string& entry : SplitFields(text, ';')) {
    const std::vector<double> v = Numbers(entry, 3, "light vector");
    lights.push_back(LightFromVector(cv::Vec3d(v[0], v[1], v[2])));
  }
  if (lights.empty()) throw std::invalid_argument("no lights in vector list '" + text + "'");
  return lights;
}

std::vector<Light> ReadLightFile(const fs::path& path) {
  // The DiLiGenT light-file reader of io (strict numbers); its errors as this API's.
  auto read_triples = [](const fs::path& file) {
    try {
      return io::ReadLightTriples(file, file.parent_path().string());
    } catch (const SampleError& e) {
      throw std::invalid_argument(e.cause() + " (in " + file.parent_path().string() + ")");
    }
  };
  std::vector<Light> lights;
  int number = 0;
  for (const cv::Vec3d& v : read_triples(path)) {
    ++number;
    try {
      lights.push_back(LightFromVector(v));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(path.string() + " light " + std::to_string(number) + ": " +
                                  e.what());
    }
  }
  if (lights.empty()) throw std::invalid_argument("no lights in " + path.string());
  const fs::path intensities = path.parent_path() / "light_intensities.txt";
  if (fs::exists(intensities)) {
    const std::vector<cv::Vec3d> e = read_triples(intensities);
    if (e.size() == lights.size())
      for (size_t i = 0; i < e.size(); ++i) lights[i].intensity = e[i];
  }
  return lights;
}

void RandomiseIntensities(std::vector<Light>* lights, cv::RNG* rng, double lo, double hi) {
  for (Light& light : *lights)
    for (int c = 0; c < 3; ++c) light.intensity[c] = rng->uniform(lo, hi);
}

}  // namespace textile::synth
