#include "indexer/synth/calibration_renderer.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "indexer/io/diligent_format.h"
#include "indexer/synth/textile_spec.h"

namespace textile::synth {
namespace {

// The sphere's normal at image point (x, y) (DiLiGenT's frame, y up); false outside.
bool Normal(const SphereScene& scene, double x, double y, cv::Vec3d* n) {
  const double nx = (x - scene.cx) / scene.radius, ny = -(y - scene.cy) / scene.radius;
  const double zz = 1 - nx * nx - ny * ny;
  if (zz <= 0) return false;
  *n = cv::Vec3d(nx, ny, std::sqrt(zz));
  return true;
}

// Renders one image: `radiance` at a point of the image, averaged over scene.supersampling^2
// sub-samples where `fine` says the pixel needs it (else its centre), then noise and clipping.
cv::Mat RenderImage(const SphereScene& scene, std::uint64_t seed,
                    const std::function<cv::Vec3d(double, double)>& radiance,
                    const std::function<bool(int, int)>& fine) {
  cv::Mat image(scene.height, scene.width, CV_32FC3);
  cv::RNG rng(seed);
  const int ss = scene.supersampling;
  for (int y = 0; y < scene.height; ++y)
    for (int x = 0; x < scene.width; ++x) {
      cv::Vec3d v(0, 0, 0);
      if (fine(x, y)) {
        for (int j = 0; j < ss; ++j)
          for (int i = 0; i < ss; ++i)
            v += radiance(x + (i + 0.5) / ss - 0.5, y + (j + 0.5) / ss - 0.5);
        v /= ss * ss;
      } else {
        v = radiance(x, y);
      }
      cv::Vec3f& out = image.at<cv::Vec3f>(y, x);
      for (int c = 0; c < 3; ++c) {
        const double noisy = v[c] + (scene.noise_sigma > 0 ? rng.gaussian(scene.noise_sigma) : 0);
        out[c] = static_cast<float>(std::clamp(noisy, 0.0, 1.0));
      }
    }
  return image;
}

bool NearRim(const SphereScene& scene, int x, int y) {
  return std::abs(std::hypot(x - scene.cx, y - scene.cy) - scene.radius) < 1.5;
}

void WriteCapture(const std::filesystem::path& dir, const std::vector<cv::Mat>& images,
                  const cv::Mat& mask) {
  std::filesystem::create_directories(dir);
  std::ofstream names(dir / "filenames.txt");
  for (size_t i = 0; i < images.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%03zu.png", i + 1);
    names << name << "\n";
    if (!cv::imwrite((dir / name).string(), io::QuantiseToPng16(images[i])))
      throw std::runtime_error((dir / name).string() + ": cannot be written");
  }
  if (!names || !cv::imwrite((dir / "mask.png").string(), mask))
    throw std::runtime_error(dir.string() + ": cannot write filenames.txt or mask.png");
}

void WriteTriples(const std::filesystem::path& path, const std::vector<cv::Vec3d>& values) {
  std::ofstream out(path);
  for (const cv::Vec3d& v : values) {
    char line[96];
    std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", v[0], v[1], v[2]);
    out << line;
  }
  if (!out) throw std::runtime_error(path.string() + ": cannot be written");
}

}  // namespace

std::vector<cv::Mat> RenderChromeSphere(const std::vector<Light>& lights,
                                        const SphereScene& scene) {
  const double alpha = scene.light_radius_deg * CV_PI / 180;
  const cv::Vec3d v(0, 0, 1);
  std::vector<cv::Mat> images(lights.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(lights.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const Light& light = lights[i];
      auto angle_at = [&](double x, double y, double* angle) {
        cv::Vec3d n;
        if (!Normal(scene, x, y, &n)) return false;
        const cv::Vec3d r = 2 * n.dot(v) * n - v;
        *angle = std::acos(std::clamp(r.dot(light.direction), -1.0, 1.0));
        return true;
      };
      auto radiance = [&](double x, double y) {
        double angle;
        if (!angle_at(x, y, &angle)) return cv::Vec3d(0, 0, 0);
        const double e = scene.environment;
        return angle < alpha ? cv::Vec3d(e, e, e) + scene.light_radiance * light.intensity
                             : cv::Vec3d(e, e, e);
      };
      // The reflected ray turns by about 2 / (r n_z) rad per pixel: supersample within a few
      // pixels of the disc's edge.
      auto fine = [&](int x, int y) {
        double angle;
        if (NearRim(scene, x, y)) return true;
        if (!angle_at(x, y, &angle)) return false;
        cv::Vec3d n;
        Normal(scene, x, y, &n);
        const double per_pixel = 2 / (scene.radius * std::max(n[2], 0.05));
        return std::abs(angle - alpha) < 3 * per_pixel;
      };
      images[i] = RenderImage(scene, HashCombine(scene.noise_seed, i), radiance, fine);
    }
  });
  return images;
}

std::vector<cv::Mat> RenderMatteSphere(const std::vector<Light>& lights,
                                       const SphereScene& scene) {
  std::vector<cv::Mat> images(lights.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(lights.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const Light& light = lights[i];
      auto radiance = [&](double x, double y) {
        cv::Vec3d n;
        if (!Normal(scene, x, y, &n)) return cv::Vec3d(0, 0, 0);
        return scene.matte_albedo * std::max(0.0, n.dot(light.direction)) * light.intensity;
      };
      auto fine = [&](int x, int y) { return NearRim(scene, x, y); };
      images[i] = RenderImage(scene, HashCombine(scene.noise_seed + 1, i), radiance, fine);
    }
  });
  return images;
}

cv::Mat SphereMask(const SphereScene& scene) {
  cv::Mat mask = cv::Mat::zeros(scene.height, scene.width, CV_8UC1);
  for (int y = 0; y < scene.height; ++y)
    for (int x = 0; x < scene.width; ++x)
      if (std::hypot(x - scene.cx, y - scene.cy) < scene.radius) mask.at<uchar>(y, x) = 255;
  return mask;
}

void WriteCalibrationCaptures(const std::filesystem::path& dir, const std::vector<Light>& lights,
                              const SphereScene& scene) {
  const cv::Mat mask = SphereMask(scene);
  WriteCapture(dir / "chrome", RenderChromeSphere(lights, scene), mask);
  WriteCapture(dir / "matte", RenderMatteSphere(lights, scene), mask);
  std::vector<cv::Vec3d> directions, intensities;
  for (const Light& light : lights) {
    directions.push_back(light.direction);
    intensities.push_back(light.intensity);
  }
  WriteTriples(dir / "light_directions.txt", directions);
  WriteTriples(dir / "light_intensities.txt", intensities);
  const nlohmann::json truth = {
      {"sphere", {{"cx", scene.cx}, {"cy", scene.cy}, {"radius", scene.radius}}},
      {"width", scene.width}, {"height", scene.height},
      {"light_radius_deg", scene.light_radius_deg}, {"light_radiance", scene.light_radiance},
      {"environment", scene.environment}, {"matte_albedo", scene.matte_albedo},
      {"noise_sigma", scene.noise_sigma}, {"supersampling", scene.supersampling}};
  std::ofstream(dir / "scene.json") << truth.dump(2) << "\n";
}

}  // namespace textile::synth
