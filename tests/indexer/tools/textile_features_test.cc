// textile-features end to end: images, a map directory and a manifest with a broken entry.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "indexer/io/npy.h"
#include "indexer/features/distance.h"
#include "indexer/features/feature_extractor.h"
#include "indexer/features/feature_json.h"
#include "indexer/photometric/surface_from_path.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/procedural_texture.h"
#include "tests/testing/read_file.h"
#include "tests/testing/temp_dir.h"

namespace textile::features {
namespace {

namespace fs = std::filesystem;
const fs::path kTool = fs::path(TEXTILE_BINARY_DIR) / "bin" / "textile-features";

class Tool : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_ / "maps");
    const Surface s = testing::RenderTexture(testing::RandomTexture(4), 48, 40, 0, "maps");
    io::WriteNpy(dir_ / "maps" / "albedo.npy", s.albedo);
    io::WriteNpy(dir_ / "maps" / "normal.npy", s.normal);  // gradient.npy absent: derived
    cv::Mat bgr;
    s.albedo.convertTo(bgr, CV_8UC3, 255);
    cv::imwrite((dir_ / "photo.png").string(), bgr);
    std::ofstream(dir_ / "broken.png") << "not a png";
  }

  // The exit status; a crash (signal) or a hang fails the test whatever status it expects.
  int Run(const std::string& args) {
    const auto r = testing::RunShellCommand(kTool.string() + " " + args + " 2> " +
                                            (dir_ / "err.txt").string());
    EXPECT_FALSE(r.crashed() || r.timed_out) << r.Describe() << "\n" << Errors();
    return r.exit_code;
  }
  std::vector<nlohmann::json> Lines(const fs::path& p) {
    std::vector<nlohmann::json> out;
    std::ifstream in(p);
    for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
    return out;
  }
  std::string Errors() { return testing::ReadFile(dir_ / "err.txt"); }
  const testing::TempDir temp_{"features_tool"};
  const fs::path dir_ = temp_.path();
};

TEST_F(Tool, ManifestWithBrokenSampleWritesTheRestAndFails) {
  std::ofstream(dir_ / "list.jsonl") << R"({"id": "a", "path": "maps", "class": "x"})"
                                     << "\n"
                                     << R"({"id": "b", "path": "photo.png", "class": "y"})"
                                     << "\n"
                                     << R"({"id": "c", "path": "broken.png"})"
                                     << "\n"
                                     << R"({"id": "d", "path": "missing_dir"})"
                                     << "\n";
  const int rc =
      Run("--list " + (dir_ / "list.jsonl").string() + " --out " + (dir_ / "out.jsonl").string());
  EXPECT_NE(rc, 0);
  const auto lines = Lines(dir_ / "out.jsonl");
  EXPECT_EQ(lines.size(), 36u + 12u);  // a: 3 data types x 12 methods; b: albedo only
  int b_lines = 0;
  for (const auto& j : lines) {
    if (j["id"] == "b") {
      ++b_lines;
      EXPECT_EQ(j["data"], "albedo");
    }
    EXPECT_TRUE(j.contains("vector") && j.contains("orientation_axis"));
  }
  EXPECT_EQ(b_lines, 12);
  const std::string err = Errors();
  EXPECT_NE(err.find("'c'"), std::string::npos) << err;
  EXPECT_NE(err.find("'d'"), std::string::npos) << err;
}

TEST_F(Tool, JsonAloneGivesTheOffsetInvariantDistance) {
  ASSERT_EQ(Run((dir_ / "maps").string() + " " + (dir_ / "photo.png").string() +
                " --methods wedge combined --data albedo --out " + (dir_ / "o.jsonl").string()),
            0);
  const auto lines = Lines(dir_ / "o.jsonl");
  ASSERT_EQ(lines.size(), 4u);
  for (const auto& j : lines) {
    if (j["method"] == "combined") {
      EXPECT_TRUE(j.contains("parts"));
      EXPECT_LE(j["vector"].size() * 4, 8192u);
    }
  }
  const FeatureVector a = FromJson(lines[0]), b = FromJson(lines[2]);  // maps vs photo, wedge
  ASSERT_EQ(a.method, Method::kWedge);
  ASSERT_EQ(b.id, "photo");
  // The JSON carries the vectors exactly: the distance from the lines alone is the distance of
  // the same inputs featurised in this process.
  const Method wedge[] = {Method::kWedge};
  const DataType albedo[] = {DataType::kAlbedo};
  const FeatureExtractor extractor;
  const FeatureVector direct_a =
      extractor.Extract(photometric::SurfaceFromPath(dir_ / "maps", "maps"), albedo, wedge).at(0);
  const FeatureVector direct_b =
      extractor.Extract(photometric::SurfaceFromPath(dir_ / "photo.png", "photo"), albedo, wedge)
          .at(0);
  const DistanceResult from_json = OffsetInvariantDistance(a, b);
  EXPECT_EQ(from_json.distance, OffsetInvariantDistance(direct_a, direct_b).distance);
  // The photo is the 8-bit rendering of the maps' albedo: close, but not the same vector.
  EXPECT_GT(from_json.distance, 0);
  EXPECT_LT(from_json.distance, 0.1 * EuclideanDistance(a.values, std::vector<float>(a.values.size(), 0.f)));
}

TEST_F(Tool, DrawsFilterBanks) {
  ASSERT_EQ(Run("--draw-filters " + (dir_ / "banks").string()), 0);
  for (const char* name :
       {"ring", "wedge", "gabor", "schmid", "leung_malik", "mr8", "mr4", "polarogram"}) {
    EXPECT_FALSE(cv::imread((dir_ / "banks" / (std::string(name) + ".png")).string()).empty())
        << name;
  }
}

TEST_F(Tool, UnknownMethodIsAUsageError) {
  EXPECT_NE(Run("--methods gabbor " + (dir_ / "photo.png").string()), 0);
  EXPECT_NE(Errors().find("gabbor"), std::string::npos);
}

}  // namespace
}  // namespace textile::features
