#include "indexer/index/featurise.h"

#include <algorithm>

namespace textile::index {

// Interim until textile::features lands: the SPEC §3 colour histogram of the albedo (8 x 8 x 8
// bins over [0,1]^3 of the linear albedo, masked pixels, normalised to sum 1; Swain & Ballard).
std::vector<proto::FeatureVector> Featurise(const Surface& surface) {
  constexpr int kBins = 8;
  proto::FeatureVector f;
  f.set_sample_id(surface.id);
  f.set_data("albedo");
  f.set_method("histogram");
  std::vector<double> hist(kBins * kBins * kBins, 0.0);
  double total = 0;
  for (int y = 0; y < surface.albedo.rows; ++y) {
    const cv::Vec3f* a = surface.albedo.ptr<cv::Vec3f>(y);
    const uchar* m = surface.mask.empty() ? nullptr : surface.mask.ptr<uchar>(y);
    for (int x = 0; x < surface.albedo.cols; ++x) {
      if (m && !m[x]) continue;
      int b[3];
      for (int c = 0; c < 3; ++c) b[c] = std::clamp(static_cast<int>(a[x][c] * kBins), 0, kBins - 1);
      hist[(b[0] * kBins + b[1]) * kBins + b[2]] += 1;
      total += 1;
    }
  }
  for (double h : hist) f.add_values(static_cast<float>(total > 0 ? h / total : 0));
  return {f};
}

std::string FeaturiseFingerprint() { return "interim-histogram-albedo-8x8x8"; }

}  // namespace textile::index
