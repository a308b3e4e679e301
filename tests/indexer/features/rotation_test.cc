// Rotation behaviour on exact procedural textures (rotating the wave vectors: no resampling).
#include <cmath>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "indexer/features/distance.h"
#include "indexer/features/feature_extractor.h"
#include "indexer/features/filter_spec.h"
#include "tests/testing/procedural_texture.h"

namespace textile::features {
namespace {

constexpr int kSize = 128;
constexpr int kTextures = 8;
constexpr double kAngles[] = {7, 23, 41, 77};  // multiples of no bin width (1, 9, 30 deg)

const FeatureVector& Find(const std::vector<FeatureVector>& v, DataType d, Method m) {
  for (const FeatureVector& fv : v)
    if (fv.data == d && fv.method == m) return fv;
  throw std::runtime_error("missing vector");
}

// features[texture][angle index + 1]; index 0 is the unrotated texture.
const std::vector<std::vector<std::vector<FeatureVector>>>& Features() {
  static const auto features = [] {
    const FeatureExtractor extractor;
    std::vector<std::vector<std::vector<FeatureVector>>> out(kTextures);
    for (int t = 0; t < kTextures; ++t) {
      const testing::ProceduralTexture tex = testing::RandomTexture(100 + t);
      out[t].push_back(extractor.Extract(testing::RenderTexture(tex, kSize, kSize, 0, "t")));
      for (double a : kAngles)
        out[t].push_back(extractor.Extract(testing::RenderTexture(tex, kSize, kSize, a, "t")));
    }
    return out;
  }();
  return features;
}

struct Case {
  DataType data;
  Method method;
  double bin_deg;  // 0 for non-directional methods
};

class RotatedCopyIsNearest : public ::testing::TestWithParam<Case> {};

// The thesis's top three methods (docs/design.md, "Evaluation") per data type: the offset-invariant
// distance from a rotated textile to its unrotated self beats every other textile, and the rotation
// comes back.
TEST_P(RotatedCopyIsNearest, AmongEightTextures) {
  const Case c = GetParam();
  const auto& f = Features();
  double worst_margin = INFINITY, worst_angle_error = 0;
  for (int t = 0; t < kTextures; ++t) {
    for (size_t a = 0; a < std::size(kAngles); ++a) {
      const FeatureVector& query = Find(f[t][a + 1], c.data, c.method);
      const DistanceResult self = OffsetInvariantDistance(query, Find(f[t][0], c.data, c.method));
      double nearest_other = INFINITY;
      for (int o = 0; o < kTextures; ++o) {
        if (o == t) continue;
        nearest_other =
            std::min(nearest_other,
                     OffsetInvariantDistance(query, Find(f[o][0], c.data, c.method)).distance);
      }
      EXPECT_LT(self.distance, nearest_other) << "texture " << t << " at " << kAngles[a] << " deg";
      worst_margin = std::min(worst_margin, nearest_other / std::max(self.distance, 1e-30));
      if (c.bin_deg > 0) {
        const double err = AngularDistanceDeg(self.rotation_deg, kAngles[a], 180);
        EXPECT_LE(err, c.bin_deg) << "texture " << t << " at " << kAngles[a] << " deg: estimated "
                                  << self.rotation_deg;
        worst_angle_error = std::max(worst_angle_error, err);
      }
    }
  }
  RecordProperty("worst_margin", std::to_string(worst_margin));
  std::printf("%s/%s: nearest other / self >= %.2f, worst angle error %.1f deg\n",
              ToString(c.data).c_str(), ToString(c.method).c_str(), worst_margin,
              worst_angle_error);
}

INSTANTIATE_TEST_SUITE_P(
    TopThreePerDataType, RotatedCopyIsNearest,
    ::testing::Values(
        Case{DataType::kAlbedo, Method::kHistogram, 0}, Case{DataType::kAlbedo, Method::kRing, 0},
        Case{DataType::kAlbedo, Method::kCombined, 9}, Case{DataType::kNormal, Method::kGabor, 30},
        Case{DataType::kNormal, Method::kRing, 0}, Case{DataType::kNormal, Method::kCombined, 9},
        Case{DataType::kGradient, Method::kHistogram, 0},
        Case{DataType::kGradient, Method::kRing, 0}, Case{DataType::kGradient, Method::kGabor, 30},
        // Beyond the top three: the other directional methods recover the angle.
        Case{DataType::kAlbedo, Method::kWedge, 9}, Case{DataType::kNormal, Method::kWedge, 9},
        Case{DataType::kAlbedo, Method::kGabor, 30},
        Case{DataType::kNormal, Method::kLeungMalik, 30}),
    [](const auto& info) { return ToString(info.param.data) + "_" + ToString(info.param.method); });

// Physical 90 deg turn (cv::rotate; normal values turned with it): the naturally invariant
// methods agree to float precision.
Surface Rotate90(const Surface& s) {
  Surface r = s;
  cv::rotate(s.albedo, r.albedo, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::rotate(s.gradient, r.gradient, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::rotate(s.mask, r.mask, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Mat n;
  cv::rotate(s.normal, n, cv::ROTATE_90_COUNTERCLOCKWISE);
  r.normal = n.clone();
  for (auto it = r.normal.begin<cv::Vec3f>(); it != r.normal.end<cv::Vec3f>(); ++it) {
    const cv::Vec3f v = *it;
    *it = {-v[1], v[0], v[2]};  // (n_x, n_y) turned by +90 deg
  }
  return r;
}

double RelativeChange(const FeatureVector& a, const FeatureVector& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.values.size(); ++i) {
    num += std::pow(double(a.values[i]) - b.values[i], 2);
    den += std::pow(double(b.values[i]), 2);
  }
  return std::sqrt(num / std::max(den, 1e-300));
}

constexpr Method kInvariant[] = {Method::kHistogram, Method::kRing, Method::kSchmid, Method::kMr8,
                                 Method::kMr4};

TEST(InvariantMethods, ExactUnderNinetyDegreeTurn) {
  const FeatureExtractor extractor;
  const Surface s = testing::RenderTexture(testing::RandomTexture(5), 96, 96, 0, "s");
  const auto a = extractor.Extract(s, kAllDataTypes, kInvariant);
  const auto b = extractor.Extract(Rotate90(s), kAllDataTypes, kInvariant);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_LT(RelativeChange(b[i], a[i]), 2e-6)
        << ToString(a[i].data) << "/" << ToString(a[i].method);
  }
}

// Arbitrary angles: worst relative change ||a - b|| / ||b|| of the compared values (log energies,
// histogram fractions) over 8 textures x 7-77 deg at 128 x 128, measured over all data types:
// histogram 0.11 (pixel-sampling noise: ~32 pixels per bin), ring 0.066, Schmid 0.020,
// MR8 0.127, MR4 0.141. The MR banks' 6 orientations are 30 deg apart and their 3:1 filters are
// narrow in angle, so on these few-wave textures the maximum energy scallops with the angle; the
// bounds assert the measurements with headroom.
TEST(InvariantMethods, NearlyUnchangedAtArbitraryAngles) {
  const std::map<Method, double> kBound = {{Method::kHistogram, 0.15},
                                           {Method::kRing, 0.10},
                                           {Method::kSchmid, 0.04},
                                           {Method::kMr8, 0.2},
                                           {Method::kMr4, 0.2}};
  const auto& f = Features();
  for (DataType d : kAllDataTypes) {
    for (Method m : kInvariant) {
      double worst = 0;
      for (int t = 0; t < kTextures; ++t)
        for (size_t a = 0; a < std::size(kAngles); ++a)
          worst = std::max(worst, RelativeChange(Find(f[t][a + 1], d, m), Find(f[t][0], d, m)));
      std::printf("%s/%s: worst relative change %.4f\n", ToString(d).c_str(), ToString(m).c_str(),
                  worst);
      EXPECT_LT(worst, kBound.at(m)) << ToString(d) << "/" << ToString(m);
    }
  }
}

}  // namespace
}  // namespace textile::features

namespace textile::features {
namespace {

// The sign convention agrees with OpenCV's: getRotationMatrix2D(+theta) turns an image
// counter-clockwise on screen, which testing::RenderTexture(+theta) reproduces exactly, and the wedge
// estimate of the resampled image against the original is +theta.
TEST(RotationConvention, MatchesOpenCvCounterClockwise) {
  const testing::ProceduralTexture tex = testing::RandomTexture(42);
  const Surface base = testing::RenderTexture(tex, 192, 192, 0, "b");
  cv::Mat warped;
  const cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(95.5f, 95.5f), 23, 1.0);
  cv::warpAffine(base.albedo, warped, m, base.albedo.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  const cv::Rect centre(48, 48, 96, 96);
  const double plus =
      cv::norm(warped(centre), testing::RenderTexture(tex, 192, 192, 23, "p").albedo(centre));
  const double minus =
      cv::norm(warped(centre), testing::RenderTexture(tex, 192, 192, -23, "m").albedo(centre));
  EXPECT_LT(plus, 0.2 * minus);

  Surface query = base;
  query.albedo = warped;
  query.has_geometry = false;
  const Method wedge[] = {Method::kWedge};
  const DataType albedo[] = {DataType::kAlbedo};
  const FeatureExtractor extractor;
  const DistanceResult r = OffsetInvariantDistance(extractor.Extract(query, albedo, wedge)[0],
                                                   extractor.Extract(base, albedo, wedge)[0]);
  EXPECT_NEAR(r.rotation_deg, 23, 9);
}

}  // namespace
}  // namespace textile::features
