// Real data: 13 Brodatz textures x 7 rotations (0, 30, 60, 90, 120, 150, 200 deg), 512 x 512 grey
// (../shared/data/brodatz-rotated/D*/NAME.ANGLE.tiff). Skipped when that directory is absent;
// a directory that is there but does not hold the 91 images fails.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>

#include <gtest/gtest.h>

#include "indexer/core/parse_number.h"
#include "indexer/io/diligent_format.h"
#include "indexer/features/distance.h"
#include "indexer/features/feature_extractor.h"
#include "indexer/features/filter_spec.h"

namespace textile::features {
namespace {

namespace fs = std::filesystem;
const fs::path kRoot = "../shared/data/brodatz-rotated";
constexpr int kTextures = 13, kAngles = 7;

struct Image {
  std::string texture;
  int angle;
  std::vector<FeatureVector> features;
};

constexpr Method kMethods[] = {Method::kHistogram,  Method::kRing,    Method::kWedge,
                               Method::kGabor,      Method::kSchmid,  Method::kMr8,
                               Method::kPolarogram, Method::kCombined};

const std::vector<Image>& Images() {
  static const std::vector<Image> images = [] {
    std::vector<Image> out;
    if (!fs::is_directory(kRoot)) return out;
    const FeatureExtractor extractor;
    const std::regex name(R"((.+)\.(\d{3})\.tiff)");
    for (const auto& dir : fs::directory_iterator(kRoot)) {
      if (!dir.is_directory()) continue;
      for (const auto& file : fs::directory_iterator(dir.path())) {
        std::smatch m;
        const std::string fname = file.path().filename().string();
        if (!std::regex_match(fname, m, name)) continue;
        const PhotometricSample sample = io::ReadPhotometricSample(file.path(), fname);
        Surface s;
        s.id = fname;
        s.albedo = sample.images.at(0);
        s.mask = sample.mask;
        const DataType albedo[] = {DataType::kAlbedo};
        out.push_back({dir.path().filename().string(), *ParseInt(m[2].str()),
                       extractor.Extract(s, albedo, kMethods)});
      }
    }
    return out;
  }();
  return images;
}

const FeatureVector& Get(const Image& im, Method m) {
  for (const FeatureVector& fv : im.features)
    if (fv.method == m) return fv;
  throw std::runtime_error("missing");
}

// Skips without the data set; fails when it is there but incomplete (the rates below were
// measured on all of it).
class BrodatzRetrieval : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::is_directory(kRoot)) GTEST_SKIP() << kRoot << " absent";
    ASSERT_EQ(Images().size(), size_t(kTextures * kAngles)) << kRoot << " lacks images";
    const auto unrotated = std::count_if(Images().begin(), Images().end(),
                                         [](const Image& i) { return i.angle == 0; });
    ASSERT_EQ(unrotated, kTextures) << kRoot << ": one unrotated image per texture expected";
  }
};

// Each rotated image's nearest unrotated image (offset-invariant distance) should be its own
// texture; measured hit rates over the 78 rotated images are asserted per method. One test
// (ctest runs each test in its own process, and the 91 images take seconds to load).
TEST_F(BrodatzRetrieval, RotatedImagesFindTheirTexture) {
  const auto& images = Images();
  // Measured: 78, 78, 78, 78, 78, 76, 71, 78 of 78.
  const std::pair<Method, double> kMinRate[] = {
      {Method::kHistogram, 0.97},  {Method::kRing, 0.97},    {Method::kWedge, 0.97},
      {Method::kGabor, 0.97},      {Method::kSchmid, 0.97},  {Method::kMr8, 0.95},
      {Method::kPolarogram, 0.85}, {Method::kCombined, 0.97}};
  for (const auto& [method, min_rate] : kMinRate) {
    int hits = 0, queries = 0;
    for (const Image& q : images) {
      if (q.angle == 0) continue;
      double best = INFINITY;
      std::string best_texture;
      for (const Image& g : images) {
        if (g.angle != 0) continue;
        const double d = OffsetInvariantDistance(Get(q, method), Get(g, method)).distance;
        if (d < best) {
          best = d;
          best_texture = g.texture;
        }
      }
      ++queries;
      hits += best_texture == q.texture;
    }
    const double rate = double(hits) / queries;
    std::printf("brodatz %s: %d / %d rotated images nearest to their texture (%.2f)\n",
                ToString(method).c_str(), hits, queries, rate);
    EXPECT_GE(rate, min_rate) << ToString(method);
  }
}

// The wedge axis recovers the rotation between an image and its own texture at 0 deg (modulo
// 180 deg): measured share within one 9 deg bin is asserted.
TEST_F(BrodatzRetrieval, WedgeEstimatesTheAngle) {
  const auto& images = Images();
  std::map<std::string, const Image*> base;
  for (const Image& im : images)
    if (im.angle == 0) base[im.texture] = &im;
  int within = 0, total = 0;
  for (const Image& q : images) {
    if (q.angle == 0) continue;
    for (Method m : {Method::kWedge}) {
      const DistanceResult r = OffsetInvariantDistance(Get(q, m), Get(*base.at(q.texture), m));
      const double err = AngularDistanceDeg(r.rotation_deg, q.angle, 180);
      ++total;
      within += err <= 9;
    }
  }
  std::printf("brodatz wedge: %d / %d rotations within one bin\n", within, total);
  EXPECT_GE(double(within) / total, 0.92);  // measured 75 / 78
}

}  // namespace
}  // namespace textile::features
