// The LBP family (lbp, clbp): hand-computed codes, exact invariance to 90 deg turns, the stored
// form (sqrt of bin fractions per radius), scikit-image's algorithm written out plainly on a
// Brodatz tile, and bad input.
#include "indexer/features/local_binary_pattern.h"

#include <cmath>
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "indexer/core/sample_error.h"
#include "indexer/features/completed_lbp.h"
#include "indexer/features/distance.h"
#include "indexer/features/feature_extractor.h"
#include "indexer/features/method_registry.h"
#include "tests/testing/procedural_texture.h"

namespace textile::features {
namespace {

namespace fs = std::filesystem;

const DataType kAlbedo[] = {DataType::kAlbedo};
const Method kPatterns[] = {Method::kLbp, Method::kClbp};

Surface Plain(const cv::Mat& grey, const std::string& id) {
  Surface s;
  s.id = id;
  cv::Mat channels[] = {grey, grey, grey};
  cv::merge(channels, 3, s.albedo);
  return s;
}

// 9 x 9, columns 0-4 black, 5-8 white: a vertical step edge.
Surface Step() {
  cv::Mat grey(9, 9, CV_32F, cv::Scalar(0));
  grey.colRange(5, 9).setTo(1.f);
  return Plain(grey, "step");
}

// The codes worked out by hand (bit p set when neighbour p, at angle 360 p / P from the +x axis,
// is not darker than the centre). Flat pixels and the black column by the edge: all P bits
// (code P). The first white column sees black where the neighbour's x offset is negative:
// (8, 1) 5 ones, (16, 2) 9, (24, 3) 13; the second white column at R = 2 sees black at
// p = 6..10 only (x offsets -1.41 .. -2): 11 ones.
TEST(Lbp, StepEdgeCodesByHand) {
  const std::vector<double> c = LbpCounts(Step(), DataType::kAlbedo);
  ASSERT_EQ(c.size(), size_t(kLbpBins));
  std::vector<double> r1(10, 0), r2(18, 0), r3(26, 0);
  r1[8] = 42, r1[5] = 7;               // 7 x 7 centres
  r2[16] = 15, r2[9] = 5, r2[11] = 5;  // 5 x 5
  r3[24] = 6, r3[13] = 3;              // 3 x 3
  std::vector<double> expected = r1;
  expected.insert(expected.end(), r2.begin(), r2.end());
  expected.insert(expected.end(), r3.begin(), r3.end());
  EXPECT_EQ(c, expected);
}

// CLBP at (8, 1) on the same edge. Magnitudes: the black column by the edge has |d| = 1 (p = 0)
// and 0.70711 (p = 1, 7), the first white one the same at p = 4, 3, 5; the mean over 49 centres
// x 8 neighbours is 7 x 2 x 2.414 / 392 = 0.086, so those two columns have M code 3, the others
// 0. The mean grey level is 21 / 49, so C = 1 on the white columns.
TEST(Clbp, StepEdgeCodesByHand) {
  const std::vector<double> c = ClbpCounts(Step(), DataType::kAlbedo);
  ASSERT_EQ(c.size(), size_t(kClbpBins));
  std::vector<double> s(10, 0), mc(20, 0);
  s[8] = 42, s[5] = 7;
  mc[0 * 2 + 0] = 21;  // black flat columns 1-3
  mc[3 * 2 + 0] = 7;   // black, by the edge
  mc[3 * 2 + 1] = 7;   // white, by the edge
  mc[0 * 2 + 1] = 14;  // white flat columns 6-7
  EXPECT_EQ(std::vector<double>(c.begin(), c.begin() + 10), s);
  EXPECT_EQ(std::vector<double>(c.begin() + 10, c.begin() + 30), mc);
}

Surface Turned(const Surface& s) {
  Surface t = s;
  for (cv::Mat* m : {&t.albedo, &t.normal, &t.gradient, &t.p, &t.q, &t.height, &t.mask})
    if (!m->empty()) cv::rotate(*m, *m, cv::ROTATE_90_COUNTERCLOCKWISE);
  return t;
}

// The neighbours of a turned image are the turned neighbours, with the same weights in the same
// order: codes and histograms are bit identical on every data type (n_z does not change value
// when the sample turns; n_x, n_y, which would, are not read).
TEST(LocalPatterns, TurnByNinetyDegreesGivesIdenticalVectors) {
  const FeatureExtractor extractor;
  const Surface s = testing::RenderTexture(testing::RandomTexture(11), 72, 60, 0, "s");
  Surface t = s;
  for (int turn = 1; turn <= 3; ++turn) {
    t = Turned(t);
    const auto a = extractor.Extract(s, kAllDataTypes, kPatterns);
    const auto b = extractor.Extract(t, kAllDataTypes, kPatterns);
    ASSERT_EQ(a.size(), 6u);
    ASSERT_EQ(b.size(), 6u);
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].raw, b[i].raw) << ToString(a[i].method) << "/" << ToString(a[i].data);
      EXPECT_EQ(a[i].values, b[i].values) << ToString(a[i].method) << "/" << ToString(a[i].data);
    }
  }
}

// Stored form: per radius sqrt(count / total), so each radius's block has unit norm (its
// fractions sum to 1), and the raw counts are whole centres: 58 x 58 at R = 1 of a 60 x 60.
TEST(LocalPatterns, EachRadiusIsASquareRootedHistogram) {
  const auto v = FeatureExtractor().Extract(
      testing::RenderTexture(testing::RandomTexture(4), 60, 60, 0, "s"), kAllDataTypes, kPatterns);
  ASSERT_EQ(v.size(), 6u);
  for (const FeatureVector& fv : v) {
    const MethodSpec& spec = Spec(fv.method);
    EXPECT_EQ(int(fv.values.size()), VectorSize(fv.method, NumChannels(fv.data)));
    EXPECT_FALSE(fv.axis.has_value());
    ASSERT_EQ(fv.parts.size(), 1u);
    size_t first = 0;
    for (size_t r = 0; r < spec.blocks.size(); ++r) {
      double fractions = 0, count = 0;
      for (size_t i = first; i < first + spec.blocks[r]; ++i) {
        fractions += double(fv.values[i]) * fv.values[i];
        count += fv.raw[i];
      }
      const int side = 60 - 2 * int(kLbpRadii[r].radius);
      const int per_centre = fv.method == Method::kClbp ? 2 : 1;  // S, and M x C
      EXPECT_NEAR(fractions, 1.0, 1e-6) << spec.name << " radius " << r;
      EXPECT_EQ(count, double(per_centre * side * side)) << spec.name << " radius " << r;
      first += spec.blocks[r];
    }
  }
}

// scikit-image's local_binary_pattern(method='uniform') written out as it computes (skimage
// _texture.pyx: neighbour values bilinearly interpolated first, sign of value - centre, changes
// counted along p), on the interior of a real Brodatz tile. The two differ only where a neighbour
// ties with the centre in exact arithmetic (8-bit data): there scikit-image's interpolated value
// is c (1 +- eps) and its sign is rounding noise, ours is 1.
std::vector<double> SkimageUniform(const cv::Mat& grey, int points, double radius) {
  const int b = int(std::ceil(radius));
  std::vector<double> hist(points + 2, 0);
  for (int r = b; r < grey.rows - b; ++r) {
    for (int c = b; c < grey.cols - b; ++c) {
      const double centre = grey.at<double>(r, c);
      std::vector<int> s(points);
      for (int p = 0; p < points; ++p) {
        const double rr = r + std::round(-radius * std::sin(2 * std::numbers::pi * p / points) * 1e5) / 1e5;
        const double cc = c + std::round(radius * std::cos(2 * std::numbers::pi * p / points) * 1e5) / 1e5;
        const int r0 = int(std::floor(rr)), r1 = int(std::ceil(rr));
        const int c0 = int(std::floor(cc)), c1 = int(std::ceil(cc));
        const double dr = rr - r0, dc = cc - c0;
        const double top = (1 - dc) * grey.at<double>(r0, c0) + dc * grey.at<double>(r0, c1);
        const double bottom = (1 - dc) * grey.at<double>(r1, c0) + dc * grey.at<double>(r1, c1);
        s[p] = (1 - dr) * top + dr * bottom - centre >= 0;
      }
      int changes = 0, ones = 0;
      for (int p = 0; p + 1 < points; ++p) changes += s[p] != s[p + 1];
      for (int p = 0; p < points; ++p) ones += s[p];
      hist[changes <= 2 ? ones : points + 1] += 1;
    }
  }
  return hist;
}

TEST(Lbp, AgreesWithScikitImageOnABrodatzTile) {
  const fs::path file = "../shared/data/brodatz-rotated/D12/bark.000.tiff";
  if (!fs::exists(file)) GTEST_SKIP() << file << " absent";
  cv::Mat grey = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(grey.empty());
  grey = grey(cv::Rect(0, 0, 128, 128)).clone();
  grey.convertTo(grey, CV_64F);
  cv::Mat albedo;
  grey.convertTo(albedo, CV_32F, 1.0 / 255);
  const std::vector<double> ours = LbpCounts(Plain(albedo, "tile"), DataType::kAlbedo);
  size_t first = 0;
  for (const LbpRadius& radius : kLbpRadii) {
    const std::vector<double> theirs = SkimageUniform(grey, radius.points, radius.radius);
    double total = 0, differ = 0;
    for (size_t k = 0; k < theirs.size(); ++k) {
      total += theirs[k];
      differ += std::abs(theirs[k] - ours[first + k]);
    }
    // Ties are a few per cent of 8-bit neighbourhoods at most; most bins agree exactly.
    EXPECT_LT(differ / total, 0.05) << "P " << radius.points;
    first += theirs.size();
  }
}

// Rotations between the 90 deg steps (resampled procedural textures): each texture stays
// nearest to itself among eight.
TEST(LocalPatterns, RotatedTexturesStayNearestThemselves) {
  const FeatureExtractor extractor;
  constexpr int kTextures = 8;
  for (Method m : kPatterns) {
    const Method one[] = {m};
    std::vector<FeatureVector> upright;
    for (int t = 0; t < kTextures; ++t)
      upright.push_back(extractor.Extract(
          testing::RenderTexture(testing::RandomTexture(200 + t), 96, 96, 0, "u"), kAlbedo, one)[0]);
    int correct = 0;
    for (int t = 0; t < kTextures; ++t) {
      const FeatureVector q = extractor.Extract(
          testing::RenderTexture(testing::RandomTexture(200 + t), 96, 96, 37, "q"), kAlbedo, one)[0];
      int best = 0;
      for (int u = 1; u < kTextures; ++u)
        if (EuclideanDistance(q, upright[u]) < EuclideanDistance(q, upright[best])) best = u;
      correct += best == t;
    }
    EXPECT_GE(correct, kTextures - 1) << ToString(m);
  }
}

TEST(LocalPatterns, BadInput) {
  Surface s = testing::RenderTexture(testing::RandomTexture(2), 16, 16, 0, "allmasked");
  s.mask = cv::Mat(16, 16, CV_8U, cv::Scalar(0));
  try {
    LbpCounts(s, DataType::kGradient);
    FAIL() << "no valid pixel accepted";
  } catch (const SampleError& e) {
    EXPECT_EQ(e.sample(), "allmasked");
    EXPECT_NE(e.cause().find("no valid gradient pixel"), std::string::npos) << e.cause();
  }
  Surface plain = s;
  plain.has_geometry = false;
  EXPECT_THROW(ClbpCounts(plain, DataType::kNormal), SampleError);  // no normal map
  EXPECT_THROW(CircularNeighbours({10, 1.0}), std::invalid_argument);  // P not a multiple of 4
  EXPECT_THROW(CircularNeighbours({8, 0.0}), std::invalid_argument);
  // 4 x 4: one radius has centres (2 x 2 at R = 1), the others none and stay zero.
  const auto tiny = FeatureExtractor().Extract(
      testing::RenderTexture(testing::RandomTexture(2), 4, 4, 0, "tiny"), kAlbedo, kPatterns);
  ASSERT_EQ(tiny.size(), 2u);
  for (const FeatureVector& fv : tiny) {
    double r1 = 0, rest = 0;
    for (int i = 0; i < int(fv.values.size()); ++i)
      (i < Spec(fv.method).blocks[0] ? r1 : rest) += double(fv.values[i]) * fv.values[i];
    EXPECT_NEAR(r1, 1.0, 1e-6);
    EXPECT_EQ(rest, 0.0);
  }
}

}  // namespace
}  // namespace textile::features
