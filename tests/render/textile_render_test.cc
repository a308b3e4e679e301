// textile-render run as a user runs it: from a textile-reconstruct directory, from a store, from
// a server; the exact top view checked from the PNG files alone; bad flags; no EGL.
#include <csignal>
#include <filesystem>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "indexer/io/surface_io.h"
#include "indexer/store/feature_store.h"
#include "tests/testing/child_process.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/render_maps.h"
#include "tests/testing/temp_dir.h"

namespace textile::render {
namespace {

namespace fs = std::filesystem;
const std::string kRender = TEXTILE_BINARY_DIR "/bin/textile-render";

class TextileRender : public ::testing::Test {
 protected:
  void SetUp() override {
    io::WriteSurface(testing::ProceduralSurface(41, 64, 3, "m1"), dir_ / "m1");
    io::WriteSurface(testing::ProceduralSurface(42, 64, 3, "m2"), dir_ / "m2");
  }
  // textile-render with `args`, stderr merged into out; `env` entries (NAME=VALUE) through env(1).
  testing::CommandResult Run(std::vector<std::string> args, const std::vector<std::string>& env = {}) {
    args.insert(args.begin(), kRender);
    if (!env.empty()) {
      args.insert(args.begin(), env.begin(), env.end());
      args.insert(args.begin(), "env");
    }
    testing::CommandOptions options;
    options.merge_stderr = true;
    options.timeout_s = 120;
    return testing::RunCommand(args, options);
  }
  testing::TempDir dir_{"textile_render"};
};

cv::Mat ReadRgb(const fs::path& path) {
  cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_UNCHANGED), rgb;
  cv::cvtColor(bgr, rgb, bgr.channels() == 4 ? cv::COLOR_BGRA2RGB : cv::COLOR_BGR2RGB);
  return rgb;
}

// What a user checks against their own computation: albedo * max(0, n . l) from albedo.png and
// normalmap.png (255 = 1.0; n = normalise(rgb / 127.5 - 1)).
TEST_F(TextileRender, TopViewBumpFromTheMapsDirectoryIsExact) {
  const fs::path out = dir_ / "top.png";
  const auto run = Run({"--maps", (dir_ / "m1").string(), "--out", out.string(), "--camera", "top", "--mode", "bump",
                        "--linear", "--light", "dir:0.3,0.4,0.85"});
  ASSERT_TRUE(testing::ExitedWith(run, 0));
  EXPECT_NE(run.out.find("wrote " + out.string() + ": 64x64, 2 triangles"), std::string::npos) << run.out;
  const cv::Mat image = ReadRgb(out), albedo = ReadRgb(dir_ / "m1" / "albedo.png"),
                normals = ReadRgb(dir_ / "m1" / "normalmap.png");
  const glm::dvec3 l = glm::normalize(glm::dvec3(0.3, 0.4, 0.85));
  int worst = 0;
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) {
      const cv::Vec3b a = albedo.at<cv::Vec3b>(r, c), n8 = normals.at<cv::Vec3b>(r, c);
      const glm::dvec3 n = glm::normalize(glm::dvec3(n8[0], n8[1], n8[2]) / 127.5 - 1.0);
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, std::abs(image.at<cv::Vec3b>(r, c)[k] -
                                         static_cast<int>(std::lround(a[k] * std::max(0.0, glm::dot(n, l))))));
    }
  EXPECT_LE(worst, 1);
}

TEST_F(TextileRender, SideBySideFromTwoDirectories) {
  const fs::path out = dir_ / "pair.png";
  const auto run = Run({"--maps", (dir_ / "m1").string(), "--match-maps", (dir_ / "m2").string(), "--rotation", "30",
                        "--geometry", "sheet", "--size", "96x64", "--out", out.string()});
  ASSERT_TRUE(testing::ExitedWith(run, 0));
  const cv::Mat image = cv::imread(out.string());
  EXPECT_EQ(image.cols, 192);
  EXPECT_EQ(image.rows, 64);
}

TEST_F(TextileRender, FromAStoreAndFromAServer) {
  {
    auto store = store::FeatureStore::Open(dir_ / "store");
    testing::CommitSurface(*store, testing::ProceduralSurface(43, 64, 3, "s1"));
  }
  const fs::path local = dir_ / "local.png", remote = dir_ / "remote.png";
  const auto run = Run({"--db", (dir_ / "store").string(), "--id", "s1", "--out", local.string(), "--size", "80x60",
                        "--geometry", "cylinder", "--light", "point:2,-2,2,1,0.9,0.8", "--light", "dir:-1,0,1"});
  ASSERT_TRUE(testing::ExitedWith(run, 0));
  EXPECT_EQ(cv::imread(local.string()).cols, 80);
  // Side by side: the sample and itself turned a quarter, the right half the left turned.
  const fs::path pair_local = dir_ / "pair_local.png", pair_remote = dir_ / "pair_remote.png";
  const std::vector<std::string> pair = {"--id", "s1", "--match-id", "s1", "--rotation", "90", "--geometry", "plane",
                                         "--camera", "orbit:0,90,3", "--size", "64x64", "--mode", "bump"};
  auto with = [](std::vector<std::string> args, const std::vector<std::string>& more) {
    args.insert(args.end(), more.begin(), more.end());
    return args;
  };
  ASSERT_TRUE(testing::ExitedWith(Run(with({"--db", (dir_ / "store").string(), "--out", pair_local.string()}, pair)), 0));
  const cv::Mat pair_image = cv::imread(pair_local.string());
  ASSERT_EQ(pair_image.cols, 128);
  EXPECT_GT(cv::norm(pair_image(cv::Rect(0, 0, 64, 64)), pair_image(cv::Rect(64, 0, 64, 64)), cv::NORM_INF), 50);
  const auto missing = Run({"--db", (dir_ / "store").string(), "--id", "nope", "--out", local.string()});
  EXPECT_TRUE(testing::ExitedWith(missing, 2));
  EXPECT_NE(missing.out.find("sample 'nope' is not in the store"), std::string::npos) << missing.out;

  testing::ChildProcess server({TEXTILE_BINARY_DIR "/bin/textile-render-server", "--db", (dir_ / "store").string(),
                                "--listen", "127.0.0.1:0"});
  const std::string line = server.ReadLine(std::chrono::seconds(60));
  const std::string address = line.substr(std::string("listening on ").size());
  const auto served = Run({"--server", address, "--id", "s1", "--out", remote.string(), "--size", "80x60",
                           "--geometry", "cylinder", "--light", "point:2,-2,2,1,0.9,0.8", "--light", "dir:-1,0,1"});
  ASSERT_TRUE(testing::ExitedWith(served, 0));
  // The same request renders the same image locally and in the server.
  EXPECT_EQ(cv::norm(cv::imread(local.string()), cv::imread(remote.string()), cv::NORM_INF), 0);
  ASSERT_TRUE(testing::ExitedWith(Run(with({"--server", address, "--out", pair_remote.string()}, pair)), 0));
  EXPECT_EQ(cv::norm(pair_image, cv::imread(pair_remote.string()), cv::NORM_INF), 0);
  const auto unknown = Run({"--server", address, "--id", "nope", "--out", remote.string()});
  EXPECT_TRUE(testing::ExitedWith(unknown, 2));
  EXPECT_NE(unknown.out.find("not in the store"), std::string::npos);
  server.Signal(SIGTERM);
  EXPECT_EQ(server.Wait(), 0);
}

TEST_F(TextileRender, BadArgumentsExitTwoWithTheReason) {
  const std::string maps = (dir_ / "m1").string(), out = (dir_ / "x.png").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--out", out}, "give one of --maps DIR"},
      {{"--maps", maps, "--out", out, "--camera", "orbit:1,2"}, "expected three numbers"},
      {{"--maps", maps, "--out", out, "--light", "sun:0,0,1"}, "expected dir:X,Y,Z"},
      {{"--maps", maps, "--out", out, "--size", "512"}, "expected WxH"},
      {{"--maps", maps, "--out", out, "--mode", "cartoon"}, "unknown mode 'cartoon'"},
      {{"--maps", maps, "--out", out, "--geometry", "cube"}, "unknown geometry 'cube'"},
      {{"--maps", maps, "--out", out, "--light", "dir:0,0,0"}, "light 0: zero direction"},
      {{"--maps", maps, "--out", out, "--size", "9000x10"}, "over the limit"},
      {{"--maps", (dir_ / "missing").string(), "--out", out}, "not a directory"},
  };
  for (const auto& [args, message] : cases) {
    const auto run = Run(args);
    EXPECT_TRUE(testing::ExitedWithFailure(run)) << message;
    EXPECT_NE(run.out.find(message), std::string::npos) << run.out;
  }
  EXPECT_TRUE(testing::ExitedWith(Run({"--maps", maps, "--out", out, "--size", "512"}), 2));
}

TEST_F(TextileRender, WithoutEglItSaysSo) {
  const auto run = Run({"--maps", (dir_ / "m1").string(), "--out", (dir_ / "x.png").string()},
                       {"__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/egl_vendor.json"});
  EXPECT_TRUE(testing::ExitedWith(run, 1));
  EXPECT_NE(run.out.find("no EGL display gives OpenGL"), std::string::npos) << run.out;
}

}  // namespace
}  // namespace textile::render
