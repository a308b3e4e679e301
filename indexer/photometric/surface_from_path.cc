#include "indexer/photometric/surface_from_path.h"

#include <cmath>

#include <opencv2/imgcodecs.hpp>

#include "indexer/io/npy.h"
#include "indexer/io/diligent_format.h"
#include "indexer/core/sample_error.h"
#include "indexer/photometric/reconstruct.h"

namespace textile::photometric {
namespace fs = std::filesystem;
namespace {


cv::Mat ReadMap(const fs::path& path, const std::string& id, int channels) {
  cv::Mat m;
  try {
    m = io::ReadNpy(path);
  } catch (const std::exception& e) {
    throw SampleError(id, e.what());
  }
  if (m.channels() != channels) {
    throw SampleError(id, path.filename().string() + " has " + std::to_string(m.channels()) +
                              " channels, expected " + std::to_string(channels));
  }
  return m;
}

Surface FromMaps(const fs::path& dir, const std::string& id) {
  Surface s;
  s.id = id;
  s.albedo = ReadMap(dir / "albedo.npy", id, 3);
  if (fs::exists(dir / "normal.npy")) {
    s.normal = ReadMap(dir / "normal.npy", id, 3);
    if (s.normal.size() != s.albedo.size())
      throw SampleError(id, "normal.npy size differs from albedo.npy");
    s.has_geometry = true;
    if (fs::exists(dir / "gradient.npy")) {
      s.gradient = ReadMap(dir / "gradient.npy", id, 1);
      if (s.gradient.size() != s.albedo.size())
        throw SampleError(id, "gradient.npy size differs from albedo.npy");
    } else {  // g = |(p, q)|, p = -n_x / n_z, q = -n_y / n_z (SPEC §1)
      s.gradient.create(s.normal.size(), CV_32FC1);
      for (int r = 0; r < s.normal.rows; ++r) {
        for (int c = 0; c < s.normal.cols; ++c) {
          const cv::Vec3f n = s.normal.at<cv::Vec3f>(r, c);
          const float nz = std::max(n[2], 1.f / kMaxSlope);
          s.gradient.at<float>(r, c) = std::min(std::hypot(n[0] / nz, n[1] / nz), kMaxSlope);
        }
      }
    }
  }
  if (fs::exists(dir / "mask.png")) {
    s.mask = cv::imread((dir / "mask.png").string(), cv::IMREAD_GRAYSCALE);
    if (s.mask.empty() || s.mask.size() != s.albedo.size()) throw SampleError(id, "bad mask.png");
  } else {
    s.mask = cv::Mat(s.albedo.size(), CV_8UC1, cv::Scalar(255));
  }
  return s;
}

}  // namespace

Surface SurfaceFromPath(const fs::path& path, const std::string& id,
                        const photometric::ReconstructOptions& options) {
  if (fs::is_directory(path) && fs::exists(path / "albedo.npy")) return FromMaps(path, id);
  PhotometricSample sample = io::ReadPhotometricSample(path, id);
  if (!sample.albedo_only) return photometric::Reconstruct(sample, options);
  Surface s;
  s.id = id;
  s.albedo = sample.images.at(0);
  s.mask = sample.mask.empty() ? cv::Mat(s.albedo.size(), CV_8UC1, cv::Scalar(255)) : sample.mask;
  s.has_geometry = false;
  return s;
}

}  // namespace textile::photometric
