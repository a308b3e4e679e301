// Zoomed queries end to end: procedural textures rendered as plain images and indexed by
// textile-index, the server started on port 0, uploads of the same textures seen nearer or
// farther searched over the query-side scale pyramid.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "query/search/query_featurizer.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/procedural_texture.h"
#include "tests/testing/query_test_util.h"
#include "tests/testing/server_process.h"
#include "tests/testing/temp_dir.h"

namespace textile::query {
namespace {

using textile::testing::ExitedWith;
using textile::testing::RunCommand;
using textile::testing::ServerProcess;
using textile::testing::TempDir;

constexpr int kTextures = 8;
constexpr int kSize = 128;

// Texture t seen with a zoom (the camera nearer: > 1): every wave's frequency divided by it,
// which is the texture resampled by the zoom exactly, without interpolation.
std::string TexturePng(int t, double zoom) {
  textile::testing::ProceduralTexture texture = textile::testing::RandomTexture(100 + t);
  for (auto& w : texture.albedo) w.frequency /= zoom;
  for (auto& w : texture.height) w.frequency /= zoom;
  const Surface s = textile::testing::RenderTexture(texture, kSize, kSize, 0, "t");
  cv::Mat bgr, png8;
  cv::cvtColor(s.albedo, bgr, cv::COLOR_RGB2BGR);
  bgr.convertTo(png8, CV_8UC3, 255.0);
  std::vector<uchar> bytes;
  cv::imencode(".png", png8, bytes);
  return std::string(bytes.begin(), bytes.end());
}

std::string Id(int t) { return "tex" + std::to_string(t); }

class Zoom : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("query_zoom");
    std::filesystem::create_directories(dir_->path() / "cat");
    std::ofstream manifest(dir_->path() / "cat" / "manifest.jsonl");
    for (int t = 0; t < kTextures; ++t) {
      std::ofstream(dir_->path() / "cat" / (Id(t) + ".png"), std::ios::binary) << TexturePng(t, 1);
      manifest << R"({"id": ")" << Id(t) << R"(", "path": ")" << Id(t) << R"(.png", "class": "c)"
               << t << "\"}\n";
    }
    manifest.close();
    const auto index = RunCommand({testing::Bin("textile-index"), "--catalogue",
                                   (dir_->path() / "cat" / "manifest.jsonl").string(), "--db",
                                   (dir_->path() / "store").string()});
    ASSERT_TRUE(ExitedWith(index, 0));
    server_ = new ServerProcess({testing::Bin("textile-query-server"), "--db",
                                 (dir_->path() / "store").string(), "--listen", "127.0.0.1:0"});
  }
  static void TearDownTestSuite() {
    delete server_;
    delete dir_;
  }
  static v1::SearchResponse Search(const std::string& png, int scales) {
    v1::SearchRequest request;
    request.set_image(png);
    request.set_scales(scales);
    request.set_k(kTextures);
    v1::SearchResponse response;
    const grpc::Status status = testing::Call(*testing::Stub(server_->address()), request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response;
  }
  static double DistanceTo(const v1::SearchResponse& r, const std::string& id) {
    for (const v1::Match& m : r.matches())
      if (m.id() == id) return m.distance();
    ADD_FAILURE() << id << " is not among the matches";
    return 0;
  }
  static TempDir* dir_;
  static ServerProcess* server_;
};
TempDir* Zoom::dir_ = nullptr;
ServerProcess* Zoom::server_ = nullptr;

TEST_F(Zoom, ZoomedQueryFoundAtRankOneByThePyramidStepThatUndoesIt) {
  // A query seen 0.8x is matched by resampling it by about 1 / 0.8: the step 2^(1/4); 1.25x by
  // 2^(-1/4).
  for (const auto& [zoom, step] : {std::pair{0.8, std::exp2(0.25)}, std::pair{1.25, std::exp2(-0.25)}}) {
    for (int t : {1, 4, 6}) {
      const std::string png = TexturePng(t, zoom);
      const v1::SearchResponse pyramid = Search(png, 3), single = Search(png, 1);
      ASSERT_GT(pyramid.matches_size(), 0);
      EXPECT_EQ(pyramid.matches(0).id(), Id(t)) << "zoom " << zoom;
      EXPECT_DOUBLE_EQ(pyramid.matches(0).scale(), step) << Id(t) << " zoom " << zoom;
      EXPECT_LT(DistanceTo(pyramid, Id(t)), DistanceTo(single, Id(t))) << Id(t) << " zoom " << zoom;
      for (const v1::Match& m : single.matches()) EXPECT_EQ(m.scale(), 1);
    }
  }
}

TEST_F(Zoom, OneScaleIsTheSingleSearchOfTheUploadsVectors) {
  // The same upload featurised here by the server's own code and sent as vectors (always one
  // search): the same matches bit for bit.
  const QueryFeaturizer featurizer(dir_->path(), photometric::ReconstructOptions{});
  const std::string png = TexturePng(3, 0.8);
  v1::SearchRequest vectors;
  for (const auto& [key, values] : featurizer.FromImage(png, "q")) {
    v1::FeatureQuery* q = vectors.mutable_vectors()->add_vectors();
    q->set_method(key.method);
    q->set_data(key.data);
    q->mutable_values()->Add(values.begin(), values.end());
  }
  vectors.set_k(kTextures);
  v1::SearchResponse expected;
  ASSERT_TRUE(testing::Call(*testing::Stub(server_->address()), vectors, &expected).ok());
  testing::ExpectSameMatches(Search(png, 1), expected, "scales 1");
}

TEST_F(Zoom, UnzoomedQueryKeepsItsTopMatchAtScaleOne) {
  for (int t = 0; t < kTextures; ++t) {
    const std::string png = TexturePng(t, 1);
    const v1::SearchResponse pyramid = Search(png, 0), single = Search(png, 1);  // 0: default 3
    ASSERT_GT(pyramid.matches_size(), 0);
    EXPECT_EQ(pyramid.matches(0).id(), single.matches(0).id());
    EXPECT_EQ(pyramid.matches(0).id(), Id(t));
    EXPECT_EQ(pyramid.matches(0).scale(), 1);
    EXPECT_EQ(pyramid.matches(0).distance(), single.matches(0).distance());
  }
}

TEST_F(Zoom, StoredSampleQueriesStaySingleScale) {
  v1::SearchRequest request;
  request.set_sample_id(Id(2));
  request.set_scales(5);
  v1::SearchResponse five, one;
  auto stub = testing::Stub(server_->address());
  ASSERT_TRUE(testing::Call(*stub, request, &five).ok());
  request.set_scales(1);
  ASSERT_TRUE(testing::Call(*stub, request, &one).ok());
  testing::ExpectSameMatches(five, one, "stored sample");
  for (const v1::Match& m : five.matches()) EXPECT_EQ(m.scale(), 1);
}

TEST_F(Zoom, OtherScaleCountsAreRefusedNamingTheField) {
  for (int scales : {2, -1, 99}) {
    v1::SearchRequest request;
    request.set_image(TexturePng(0, 1));
    request.set_scales(scales);
    v1::SearchResponse response;
    const grpc::Status status = testing::Call(*testing::Stub(server_->address()), request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << scales;
    EXPECT_NE(status.error_message().find("scales"), std::string::npos) << status.error_message();
  }
}

TEST_F(Zoom, TextileQueryPrintsEachMatchsScale) {
  const auto path = dir_->path() / "zoomed.png";
  std::ofstream(path, std::ios::binary) << TexturePng(5, 1.25);
  const auto run = RunCommand({testing::Bin("textile-query"), "--server", server_->address(),
                               "--image", path.string(), "--scales", "3", "--k", "3", "--json"});
  ASSERT_TRUE(ExitedWith(run, 0)) << run.Describe();
  const auto line = nlohmann::json::parse(run.out);
  ASSERT_EQ(line["matches"].size(), 3u);
  EXPECT_EQ(line["matches"][0]["id"], Id(5));
  EXPECT_DOUBLE_EQ(line["matches"][0]["scale"].get<double>(), std::exp2(-0.25));
}

}  // namespace
}  // namespace textile::query
