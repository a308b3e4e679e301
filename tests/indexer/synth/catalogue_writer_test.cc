#include "indexer/synth/catalogue_writer.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "indexer/core/surface.h"
#include "indexer/io/npy.h"
#include "indexer/io/diligent_format.h"
#include "tests/testing/read_file.h"
#include "tests/testing/synth_test_util.h"
#include "tests/testing/temp_dir.h"

namespace textile::synth {
namespace {
namespace fs = std::filesystem;
using ::textile::testing::ReadFile;

// A written sample read back with its ground truth (normal, albedo, height) and synth.json's
// periodic flag.
struct WrittenSample {
  PhotometricSample sample;
  cv::Mat normal, albedo, height;
  bool periodic;
};

WrittenSample ReadWritten(const fs::path& d, const std::string& id) {
  return {io::ReadPhotometricSample(d, id), io::ReadNpy(d / "normal_gt.npy"), io::ReadNpy(d / "albedo_gt.npy"),
          io::ReadNpy(d / "height_gt.npy"),
          nlohmann::json::parse(ReadFile(d / "synth.json"))["periodic"].get<bool>()};
}

// A small noise-free catalogue: 2 textiles x (0, 90 deg and one random rotation), 48 x 48,
// 4 lights at slant 50, cast shadows on, one noise realisation.
CatalogueOptions SmallOptions() {
  CatalogueOptions o;
  o.seed = 42;
  o.width = o.height = 48;
  o.weaves = {Weave::kTwill21, Weave::kHoundstooth};
  o.classes = 2;
  o.rotations = {0, 90};
  o.random_rotations = 1;
  o.lights = RingLights(4, 50, 10);
  o.random_intensities = true;
  o.render.cast_shadows = true;
  o.render.noise_sigma = 0;
  return o;
}

class SynthCatalogue : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One directory per process: ctest runs each test of this suite in its own process, in parallel.
    temp_ = new ::textile::testing::TempDir("synth_catalogue");
    dir_ = temp_->path() / "catalogue";
    summary_ = GenerateCatalogue(dir_, SmallOptions());
  }
  static void TearDownTestSuite() {
    delete temp_;
    temp_ = nullptr;
  }

  static std::vector<nlohmann::json> Manifest() {
    std::vector<nlohmann::json> lines;
    std::ifstream in(dir_ / "manifest.jsonl");
    std::string line;
    while (std::getline(in, line)) lines.push_back(nlohmann::json::parse(line));
    return lines;
  }

  static inline ::textile::testing::TempDir* temp_ = nullptr;
  static inline fs::path dir_;
  static inline CatalogueSummary summary_;
};

TEST_F(SynthCatalogue, ManifestListsEverySampleWithItsClass) {
  const std::vector<nlohmann::json> lines = Manifest();
  ASSERT_EQ(lines.size(), 6u);
  ASSERT_EQ(summary_.entries.size(), 6u);
  std::map<std::string, int> per_class;
  std::set<std::string> ids;
  for (const nlohmann::json& j : lines) {
    ASSERT_TRUE(j.contains("id") && j.contains("path") && j.contains("class")) << j.dump();
    EXPECT_TRUE(fs::is_directory(dir_ / j["path"].get<std::string>())) << j.dump();
    EXPECT_TRUE(fs::path(j["path"].get<std::string>()).is_relative());
    ids.insert(j["id"].get<std::string>());
    ++per_class[j["class"].get<std::string>()];
  }
  EXPECT_EQ(ids.size(), 6u);  // unique ids
  ASSERT_EQ(per_class.size(), 2u);
  EXPECT_EQ(per_class["c00_twill_2_1"], 3);
  EXPECT_EQ(per_class["c01_houndstooth"], 3);
}

TEST_F(SynthCatalogue, SamplesReadBackThroughPhotometricSample) {
  for (const CatalogueEntry& e : summary_.entries) {
    const PhotometricSample s = io::ReadPhotometricSample(dir_ / e.path, e.id);
    ASSERT_EQ(s.num_lights(), 4) << e.id;
    EXPECT_EQ(s.width(), 48);
    EXPECT_EQ(s.height(), 48);
    EXPECT_EQ(cv::countNonZero(s.mask), 48 * 48);
    const std::vector<Light> expected = SmallOptions().lights;
    for (int i = 0; i < 4; ++i) {
      EXPECT_LT(cv::norm(s.light_directions[i] - expected[i].direction), 1e-8);
      for (int c = 0; c < 3; ++c) {
        EXPECT_GE(s.light_intensities[i][c], 0.8);
        EXPECT_LE(s.light_intensities[i][c], 1.2);
      }
    }
    const nlohmann::json meta = nlohmann::json::parse(ReadFile(dir_ / e.path / "synth.json"));
    EXPECT_EQ(meta["class"], e.class_name);
    EXPECT_DOUBLE_EQ(meta["rotation_deg"].get<double>(), e.rotation_deg);
    EXPECT_EQ(meta["textile"]["weave"], e.class_name.substr(4));
    EXPECT_EQ(meta["lights"].size(), 4u);
  }
  // Fixed rotations first, then the random one in [0, 360).
  EXPECT_EQ(summary_.entries[0].rotation_deg, 0);
  EXPECT_EQ(summary_.entries[1].rotation_deg, 90);
  EXPECT_GE(summary_.entries[2].rotation_deg, 0);
  EXPECT_LT(summary_.entries[2].rotation_deg, 360);
}

TEST_F(SynthCatalogue, GroundTruthIsUnitAndConsistentWithHeight) {
  for (const CatalogueEntry& e : summary_.entries) {
    const cv::Mat n = io::ReadNpy(dir_ / e.path / "normal_gt.npy"),
                  h = io::ReadNpy(dir_ / e.path / "height_gt.npy");
    const cv::Mat a = io::ReadNpy(dir_ / e.path / "albedo_gt.npy");
    ASSERT_EQ(n.type(), CV_32FC3);
    ASSERT_EQ(h.type(), CV_32FC1);
    ASSERT_EQ(a.type(), CV_32FC3);
    ASSERT_EQ(n.size(), cv::Size(48, 48));
    for (int r = 0; r < 48; ++r)
      for (int c = 0; c < 48; ++c) ASSERT_NEAR(cv::norm(n.at<cv::Vec3f>(r, c)), 1, 1e-5);
    // See heightfield_test.cc: a few degrees by central differences, and an exact identity
    // between the height and the normals' gradients.
    const std::vector<double> errors = testing::NormalVsHeightErrors(h, n);
    EXPECT_LT(testing::Percentile(errors, 0.5), 4.0) << e.id;
    EXPECT_LT(testing::Percentile(errors, 0.9), 6.5) << e.id;
    cv::Mat p, q, g;  // the gradients every tool derives (clamped to ±kMaxSlope)
    NormalsToGradients(n, cv::Mat(n.size(), CV_8UC1, cv::Scalar(255)), &p, &q, &g);
    const std::vector<double> residuals = testing::GradientResiduals(h, p, q);
    EXPECT_LT(testing::Percentile(residuals, 0.5), 0.005) << e.id;
    EXPECT_LT(testing::Percentile(residuals, 0.99), 0.025) << e.id;
  }
}

TEST_F(SynthCatalogue, LambertianRerenderMatchesImagesWhereUnshadowed) {
  for (const CatalogueEntry& e : summary_.entries) {
    const WrittenSample written = ReadWritten(dir_ / e.path, e.id);
    const auto& [s, n, a, h, periodic] = written;
    int lit = 0, shadowed = 0;
    for (int i = 0; i < s.num_lights(); ++i) {
      const cv::Mat visible = CastShadowVisibility(h, s.light_directions[i], periodic);
      for (int r = 0; r < 48; ++r)
        for (int c = 0; c < 48; ++c) {
          const double shade =
              std::max(0.0, cv::Vec3d(n.at<cv::Vec3f>(r, c)).dot(s.light_directions[i]));
          for (int ch = 0; ch < 3; ++ch) {
            const double expected = a.at<cv::Vec3f>(r, c)[ch] * s.light_intensities[i][ch] * shade;
            const double got = s.images[i].at<cv::Vec3f>(r, c)[ch];
            if (visible.at<unsigned char>(r, c)) {
              // 1e-3 relative, plus half a 16-bit step of quantisation.
              ASSERT_LE(std::abs(got - expected), 1e-3 * expected + 0.5 / 65535 + 1e-7)
                  << e.id << " light " << i << " at " << r << "," << c;
              ++lit;
            } else {
              ASSERT_LE(got, 0.5 / 65535 + 1e-7);  // a cast shadow is black (no ambient term)
              ++shadowed;
            }
          }
        }
    }
    EXPECT_GT(lit, 0);
    EXPECT_LT(shadowed, lit);
  }
}

TEST_F(SynthCatalogue, WoodhamPhotometricStereoRecoversTheGroundTruth) {
  // At pixels lit by every light, I_c / E_c = k_d,c (L n) is solved exactly by least
  // squares (Woodham 1980), so the captures and normal_gt / albedo_gt tell one story.
  for (const CatalogueEntry& e : summary_.entries) {
    const WrittenSample written = ReadWritten(dir_ / e.path, e.id);
    const auto& [s, n, a, h, periodic] = written;
    const int k = s.num_lights();
    cv::Mat lights(k, 3, CV_64F);
    std::vector<cv::Mat> visible;
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < 3; ++j) lights.at<double>(i, j) = s.light_directions[i][j];
      visible.push_back(CastShadowVisibility(h, s.light_directions[i], periodic));
    }
    double worst_deg = 0, worst_albedo = 0;
    int solved = 0;
    for (int r = 0; r < 48; ++r)
      for (int c = 0; c < 48; ++c) {
        bool usable = true;
        cv::Mat obs(k, 1, CV_64F);
        const cv::Vec3d gt_n(n.at<cv::Vec3f>(r, c));
        for (int i = 0; i < k && usable; ++i)
          usable = visible[i].at<unsigned char>(r, c) && gt_n.dot(s.light_directions[i]) > 0.2;
        if (!usable) continue;
        for (int ch = 0; ch < 3; ++ch) {
          for (int i = 0; i < k; ++i)
            obs.at<double>(i) = s.images[i].at<cv::Vec3f>(r, c)[ch] / s.light_intensities[i][ch];
          cv::Mat t;
          cv::solve(lights, obs, t, cv::DECOMP_SVD);
          const cv::Vec3d tv(t.at<double>(0), t.at<double>(1), t.at<double>(2));
          const double albedo = cv::norm(tv);
          worst_albedo =
              std::max(worst_albedo, std::abs(albedo - a.at<cv::Vec3f>(r, c)[ch]) / albedo);
          if (albedo > 0.02)  // dark channels carry little direction information at 16 bits
            worst_deg =
                std::max(worst_deg, std::acos(std::min(1.0, tv.dot(gt_n) / albedo)) * 180 / CV_PI);
        }
        ++solved;
      }
    EXPECT_GT(solved, 48 * 48 / 10) << e.id;  // steep yarn flanks: ~17% see all 4 lights at 50 deg
    EXPECT_LT(worst_deg, 0.5) << e.id;
    EXPECT_LT(worst_albedo, 5e-3) << e.id;
  }
}

TEST(SynthCatalogueRun, SameSeedSameBytesOtherSeedOtherImages) {
  const ::textile::testing::TempDir temp("synth_determinism");
  const fs::path a = temp / "a", b = temp / "b", c = temp / "c";
  CatalogueOptions o = SmallOptions();
  o.width = o.height = 24;
  o.classes = 1;
  o.render.noise_sigma = 0.01;
  GenerateCatalogue(a, o);
  GenerateCatalogue(b, o);
  o.seed = 43;
  GenerateCatalogue(c, o);
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(a)) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), a);
    EXPECT_EQ(ReadFile(a / rel), ReadFile(b / rel)) << rel;
    ++files;
  }
  EXPECT_EQ(files, 1 + 3 * (4 + 8));  // manifest + per sample 4 images and 8 other files
  EXPECT_NE(ReadFile(a / "c00_twill_2_1/r00/001.png"), ReadFile(c / "c00_twill_2_1/r00/001.png"));
}

TEST(SynthCatalogueRun, DefaultCatalogueIsSixClassesTimesThreeRotations) {
  const CatalogueOptions o = DefaultCatalogueOptions();
  EXPECT_EQ(o.width, 128);
  EXPECT_EQ(o.lights.size(), 4u);
  EXPECT_EQ(o.classes * (o.rotations.size() + o.random_rotations), 18u);
  std::set<std::string> weaves;
  for (int k = 0; k < o.classes; ++k) weaves.insert(ToString(CatalogueClassSpec(o, k).weave));
  EXPECT_EQ(weaves.size(), 6u);
  // Different textiles look different: no two classes share their first warp colour.
  std::set<std::vector<float>> colours;
  for (int k = 0; k < o.classes; ++k) {
    const cv::Vec3f c = CatalogueClassSpec(o, k).warp_colours[0];
    colours.insert({c[0], c[1], c[2]});
  }
  EXPECT_EQ(colours.size(), 6u);
  EXPECT_THROW(
      [] {
        CatalogueOptions bad = DefaultCatalogueOptions();
        bad.width = 4;
        const ::textile::testing::TempDir temp("synth_never");
        GenerateCatalogue(temp / "catalogue", bad);
      }(),
      std::invalid_argument);
}

}  // namespace
}  // namespace textile::synth
