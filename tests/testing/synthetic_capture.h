#pragma once

// In-memory Lambertian captures of analytic heightfields for photometric-stereo tests: exact
// normals, no resampling, controllable noise, attached and cast shadows.
#include <cmath>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "indexer/core/photometric_sample.h"

namespace textile::testing {

// h(x, y) = sum_k a_k sin(2 pi (u_k x + v_k y) / size + phase_k), x right, y up, pixel units;
// periodic over size x size when u_k, v_k are integers.
struct Heightfield {
  int size = 64;
  struct Wave { double a, u, v, phase; };
  std::vector<Wave> waves = {{3.0, 2, 1, 0.3}, {2.0, -1, 3, 1.1}, {1.0, 4, -2, 2.0}};

  double Height(double x, double y) const {
    double h = 0;
    for (const Wave& w : waves) h += w.a * std::sin(2 * M_PI * (w.u * x + w.v * y) / size + w.phase);
    return h;
  }
  // (p, q) = (dh/dx, dh/dy), exact.
  cv::Vec2d Gradient(double x, double y) const {
    cv::Vec2d g(0, 0);
    for (const Wave& w : waves) {
      const double c = w.a * std::cos(2 * M_PI * (w.u * x + w.v * y) / size + w.phase) * 2 * M_PI / size;
      g[0] += c * w.u;
      g[1] += c * w.v;
    }
    return g;
  }
  // Pixel (row, col) sits at x = col, y = size - 1 - row (row 0 is the top).
  cv::Mat HeightMap() const {
    cv::Mat h(size, size, CV_32FC1);
    for (int r = 0; r < size; ++r)
      for (int c = 0; c < size; ++c) h.at<float>(r, c) = static_cast<float>(Height(c, size - 1 - r));
    return h;
  }
  cv::Mat NormalMap() const {
    cv::Mat n(size, size, CV_32FC3);
    for (int r = 0; r < size; ++r)
      for (int c = 0; c < size; ++c) {
        const cv::Vec2d g = Gradient(c, size - 1 - r);
        n.at<cv::Vec3f>(r, c) = cv::Vec3f(cv::normalize(cv::Vec3d(-g[0], -g[1], 1)));
      }
    return n;
  }
};

inline std::vector<cv::Vec3d> RingOfLights(int count, double slant_deg, double tilt0_deg = 10) {
  std::vector<cv::Vec3d> lights;
  const double s = slant_deg * M_PI / 180;
  for (int i = 0; i < count; ++i) {
    const double t = (tilt0_deg + 360.0 * i / count) * M_PI / 180;
    lights.emplace_back(std::cos(t) * std::sin(s), std::sin(t) * std::sin(s), std::cos(s));
  }
  return lights;
}

struct CaptureOptions {
  double noise_sigma = 0;     // Gaussian, fraction of full scale
  bool cast_shadows = false;  // march the heightfield towards each light
  double specular = 0;        // Blinn-Phong lobe weight (exponent 50), viewer at +z
  unsigned seed = 1;
  cv::Vec3d albedo = {0.6, 0.5, 0.4};
};

inline PhotometricSample Capture(const Heightfield& field, const std::vector<cv::Vec3d>& lights,
                                 const CaptureOptions& options, const std::string& id = "synthetic") {
  PhotometricSample s;
  s.id = id;
  s.light_directions = lights;
  s.light_intensities.assign(lights.size(), cv::Vec3d(1, 1, 1));
  s.mask = cv::Mat(field.size, field.size, CV_8UC1, cv::Scalar(255));
  const cv::Mat normal = field.NormalMap();
  const cv::Mat height = field.HeightMap();
  std::mt19937 rng(options.seed);
  std::normal_distribution<float> gauss(0.f, 1.f);
  auto noise = [&](std::mt19937& g) { return static_cast<float>(options.noise_sigma) * gauss(g); };
  for (size_t i = 0; i < lights.size(); ++i) {
    const cv::Vec3d l = cv::normalize(lights[i]);
    cv::Mat image(field.size, field.size, CV_32FC3);
    const double run = std::hypot(l[0], l[1]);
    for (int r = 0; r < field.size; ++r)
      for (int c = 0; c < field.size; ++c) {
        const cv::Vec3d n(normal.at<cv::Vec3f>(r, c));
        double shade = std::max(0.0, n.dot(l));
        if (options.cast_shadows && shade > 0 && run > 1e-9) {
          // Step towards the light in the image plane (x right = +col, y up = -row), wrapping.
          const double rise = l[2] / run, h0 = height.at<float>(r, c);
          for (int k = 1; k < field.size; ++k) {
            const double x = c + k * l[0] / run, y = (field.size - 1 - r) + k * l[1] / run;
            if (field.Height(x, y) > h0 + k * rise) {
              shade = 0;
              break;
            }
          }
        }
        const cv::Vec3d half = cv::normalize(l + cv::Vec3d(0, 0, 1));
        const double spec = options.specular * std::pow(std::max(0.0, n.dot(half)), 50.0) *
                            (n.dot(l) > 0 ? 1.0 : 0.0);
        for (int ch = 0; ch < 3; ++ch)
          image.at<cv::Vec3f>(r, c)[ch] =
              static_cast<float>(options.albedo[ch] * shade + spec) + noise(rng);
      }
    s.filenames.push_back(std::to_string(i + 1) + ".png");
    s.images.push_back(image);
  }
  return s;
}

}  // namespace textile::testing
