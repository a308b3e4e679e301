#include "tests/testing/procedural_texture.h"

#include <cmath>
#include <random>

namespace textile::testing {

ProceduralTexture RandomTexture(uint32_t seed, int waves) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  ProceduralTexture t;
  auto make = [&](double slope) {
    std::vector<Wave> out;
    for (int i = 0; i < waves; ++i) {
      Wave w;
      w.frequency = 0.02 + 0.28 * unit(rng);
      w.angle_deg = 360 * unit(rng);
      w.phase = 2 * M_PI * unit(rng);
      // Height amplitude from a target slope 2 pi f a; albedo amplitude in [0.1, 0.4].
      w.amplitude = slope > 0 ? slope * (0.3 + 0.7 * unit(rng)) / (2 * M_PI * w.frequency)
                              : 0.1 + 0.3 * unit(rng);
      out.push_back(w);
    }
    return out;
  };
  t.height = make(0.15);
  t.albedo = make(0);
  for (int c = 0; c < 3; ++c) {
    t.base[c] = 0.2 + 0.4 * unit(rng);
    t.tint[c] = 0.05 + 0.15 * unit(rng);
  }
  return t;
}

Surface RenderTexture(const ProceduralTexture& t, int rows, int cols, double rotation_deg,
                      const std::string& id) {
  Surface s;
  s.id = id;
  s.albedo.create(rows, cols, CV_32FC3);
  s.normal.create(rows, cols, CV_32FC3);
  s.p.create(rows, cols, CV_32FC1);
  s.q.create(rows, cols, CV_32FC1);
  s.gradient.create(rows, cols, CV_32FC1);
  s.height.create(rows, cols, CV_32FC1);
  s.mask = cv::Mat(rows, cols, CV_8UC1, cv::Scalar(255));
  s.has_geometry = true;
  struct K {
    double kx, ky, a, phase;
  };
  auto rotate = [&](const std::vector<Wave>& waves) {
    std::vector<K> out;
    for (const Wave& w : waves) {
      const double ang = (w.angle_deg + rotation_deg) * M_PI / 180;
      const double k = 2 * M_PI * w.frequency;
      out.push_back({k * std::cos(ang), k * std::sin(ang), w.amplitude, w.phase});
    }
    return out;
  };
  const std::vector<K> hk = rotate(t.height), ak = rotate(t.albedo);
  const double cx = (cols - 1) / 2.0, cy = (rows - 1) / 2.0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double x = c - cx, y = cy - r;  // x right, y up, about the centre
      double h = 0, hx = 0, hy = 0, m = 0;
      for (const K& k : hk) {
        const double arg = k.kx * x + k.ky * y + k.phase;
        h += k.a * std::cos(arg);
        hx -= k.a * k.kx * std::sin(arg);
        hy -= k.a * k.ky * std::sin(arg);
      }
      for (const K& k : ak) m += k.a * std::cos(k.kx * x + k.ky * y + k.phase);
      const double norm = std::sqrt(1 + hx * hx + hy * hy);
      s.normal.at<cv::Vec3f>(r, c) = {float(-hx / norm), float(-hy / norm), float(1 / norm)};
      s.p.at<float>(r, c) = float(hx);
      s.q.at<float>(r, c) = float(hy);
      s.gradient.at<float>(r, c) = float(std::hypot(hx, hy));
      s.height.at<float>(r, c) = float(h);
      cv::Vec3f a;
      for (int ch = 0; ch < 3; ++ch) a[ch] = float(std::max(0.0, t.base[ch] + t.tint[ch] * m));
      s.albedo.at<cv::Vec3f>(r, c) = a;
    }
  }
  return s;
}

}  // namespace textile::testing
