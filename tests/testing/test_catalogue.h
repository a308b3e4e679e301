#pragma once

// Small synthetic DiLiGenT catalogues for the indexer tests: Lambertian-shaded sinusoid
// heightfields under 4 lights, written with io::WritePhotometricSample (16-bit RGB PNGs).

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "indexer/core/photometric_sample.h"
#include "indexer/io/diligent_format.h"

namespace textile::testing {
namespace fs = std::filesystem;

inline const std::vector<cv::Vec3d>& TestLights() {
  static const std::vector<cv::Vec3d> lights = {
      {0.5, 0.0, 0.866}, {0.0, 0.5, 0.866}, {-0.5, 0.0, 0.866}, {0.0, -0.5, 0.866}};
  return lights;
}

// h(x, y) = a sin(2 pi fx x / w) cos(2 pi fy y / h); albedo varies with the seed. Images are
// named img0.png, img1.png, ...
inline void WriteSample(const fs::path& dir, int width, int height, int seed, int num_lights = 4) {
  const double a = 1.5 + 0.3 * (seed % 5), fx = 1 + seed % 3, fy = 1 + (seed / 3) % 3;
  const cv::Vec3d albedo(0.35 + 0.05 * (seed % 7), 0.5, 0.65 - 0.04 * (seed % 5));
  const auto& lights = TestLights();
  PhotometricSample sample;
  sample.id = dir.filename().string();
  for (int i = 0; i < num_lights; ++i) {
    const cv::Vec3d l = lights[i % lights.size()];
    cv::Mat image(height, width, CV_32FC3);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        // Gradients in x right, y up (row 0 at the top).
        const double u = 2 * M_PI * fx * x / width, v = 2 * M_PI * fy * y / height;
        const double p = a * 2 * M_PI * fx / width * std::cos(u) * std::cos(v);
        const double q = -(-a * 2 * M_PI * fy / height * std::sin(u) * std::sin(v));
        cv::Vec3d n(-p, -q, 1);
        n /= cv::norm(n);
        const double shade = std::max(0.0, n.dot(l));
        const double tint = 1.0 + 0.2 * std::sin(0.37 * x + 0.11 * y + seed);
        for (int c = 0; c < 3; ++c)
          image.at<cv::Vec3f>(y, x)[c] = static_cast<float>(0.8 * albedo[c] * tint * shade);
      }
    sample.filenames.push_back("img" + std::to_string(i) + ".png");
    sample.images.push_back(image);
    sample.light_directions.push_back(l);
    sample.light_intensities.push_back({1, 1, 1});
  }
  sample.mask = cv::Mat(height, width, CV_8UC1, cv::Scalar(255));
  io::WritePhotometricSample(dir, sample);
}

struct TestCatalogue {
  fs::path root;
  fs::path manifest;
  std::vector<std::string> ids;
};

// n samples, sizes cycling over 32..64, ids s000..; manifest.jsonl in root.
inline TestCatalogue WriteCatalogue(const fs::path& root, int n, int min_size = 32,
                                    int max_size = 64) {
  fs::remove_all(root);
  fs::create_directories(root);
  TestCatalogue cat{root, root / "manifest.jsonl", {}};
  std::ofstream manifest(cat.manifest);
  for (int i = 0; i < n; ++i) {
    char id[16];
    std::snprintf(id, sizeof(id), "s%03d", i);
    const int size = min_size + (i * 8) % (max_size - min_size + 8);
    WriteSample(root / "samples" / id, std::min(size, max_size), std::min(size, max_size), i);
    manifest << R"({"id": ")" << id << R"(", "path": "samples/)" << id << R"(", "class": "c)"
             << i % 4 << "\"}\n";
    cat.ids.push_back(id);
  }
  return cat;
}

}  // namespace textile::testing
