#include "indexer/io/surface_io.h"

#include <sys/stat.h>

#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "indexer/core/sample_error.h"
#include "indexer/io/npy.h"
#include "tests/testing/temp_dir.h"

namespace textile::io {
namespace {
namespace fs = std::filesystem;

Surface MakeSurface(bool geometry, int rows = 12, int cols = 16) {
  Surface s;
  s.id = "s1";
  s.albedo.create(rows, cols, CV_32FC3);
  cv::randu(s.albedo, 0, 2);
  s.mask = cv::Mat(rows, cols, CV_8UC1, cv::Scalar(255));
  s.mask(cv::Rect(0, 0, 3, 4)).setTo(0);
  if (!geometry) return s;
  s.has_geometry = true;
  s.normal.create(rows, cols, CV_32FC3);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      s.normal.at<cv::Vec3f>(r, c) = cv::normalize(cv::Vec3f(0.1f * (c - 8), 0.05f * (r - 6), 1.f));
  NormalsToGradients(s.normal, s.mask, &s.p, &s.q, &s.gradient);
  s.height.create(rows, cols, CV_32FC1);
  cv::randn(s.height, 0, 3);
  return s;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() &&
         (a.empty() || cv::norm(a, b, cv::NORM_INF) == 0);
}

std::set<std::string> Names(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

ino_t Inode(const fs::path& path) {
  struct stat st {};
  EXPECT_EQ(stat(path.c_str(), &st), 0) << path;
  return st.st_ino;
}

std::string SampleErrorOf(const fs::path& dir) {
  try {
    ReadSurface(dir, "s1");
  } catch (const SampleError& e) {
    return e.what();
  }
  return "read";
}

class SurfaceIo : public ::testing::Test {
 protected:
  textile::testing::TempDir tmp_{"surface_io"};
};

TEST_F(SurfaceIo, WritesEveryFileAndReadsTheSameSurfaceBack) {
  const Surface s = MakeSurface(true);
  WriteSurface(s, tmp_ / "out");
  EXPECT_EQ(Names(tmp_ / "out"), std::set<std::string>(kSurfaceFiles.begin(), kSurfaceFiles.end()));
  EXPECT_EQ(Names(tmp_.path()), std::set<std::string>{"out"});  // no staging directory left
  const Surface back = ReadSurface(tmp_ / "out", "s1");
  EXPECT_TRUE(back.has_geometry);
  for (auto [a, b] : {std::pair{&s.albedo, &back.albedo}, {&s.normal, &back.normal}, {&s.p, &back.p},
                      {&s.q, &back.q}, {&s.gradient, &back.gradient}, {&s.height, &back.height},
                      {&s.mask, &back.mask}})
    EXPECT_TRUE(Same(*a, *b));
}

TEST_F(SurfaceIo, AlbedoOnlySurfaceHasNoGeometryFiles) {
  WriteSurface(MakeSurface(false), tmp_ / "out");
  EXPECT_EQ(Names(tmp_ / "out"), (std::set<std::string>{"albedo.npy", "albedo.png", "normalmap.png",
                                                        "mask.png", "maps.json"}));
  const Surface back = ReadSurface(tmp_ / "out", "s1");
  EXPECT_FALSE(back.has_geometry);
  EXPECT_TRUE(back.normal.empty() && back.height.empty());
}

TEST_F(SurfaceIo, MissingGradientsAreDerivedByNormalsToGradients) {
  const Surface s = MakeSurface(true);
  fs::create_directories(tmp_ / "maps");
  WriteNpy(tmp_ / "maps" / "albedo.npy", s.albedo);
  WriteNpy(tmp_ / "maps" / "normal.npy", s.normal);
  cv::imwrite((tmp_ / "maps" / "mask.png").string(), s.mask);
  const Surface back = ReadSurface(tmp_ / "maps", "s1");
  EXPECT_TRUE(Same(back.p, s.p));
  EXPECT_TRUE(Same(back.q, s.q));
  EXPECT_TRUE(Same(back.gradient, s.gradient));
  EXPECT_EQ(back.gradient.at<float>(0, 0), 0.f);  // outside the mask
  EXPECT_GT(back.gradient.at<float>(11, 15), 0.1f);
  EXPECT_TRUE(back.height.empty());  // not integrated here
  fs::remove(tmp_ / "maps" / "mask.png");
  EXPECT_EQ(cv::countNonZero(ReadSurface(tmp_ / "maps", "s1").mask), 12 * 16);  // all inside
}

TEST_F(SurfaceIo, ReplacesASurfaceDirectoryWholeWithOneRename) {
  WriteSurface(MakeSurface(true), tmp_ / "out");
  const ino_t before = Inode(tmp_ / "out");
  const Surface albedo_only = MakeSurface(false);
  WriteSurface(albedo_only, tmp_ / "out");
  // A new directory took the old one's place (not files moved into it), so no stale geometry
  // file of the first surface survives.
  EXPECT_NE(Inode(tmp_ / "out"), before);
  EXPECT_FALSE(fs::exists(tmp_ / "out" / "normal.npy"));
  EXPECT_TRUE(Same(ReadSurface(tmp_ / "out", "s1").albedo, albedo_only.albedo));
  EXPECT_EQ(Names(tmp_.path()), std::set<std::string>{"out"});
}

TEST_F(SurfaceIo, RefusesToReplaceADirectoryHoldingOtherFiles) {
  fs::create_directories(tmp_ / "mine");
  std::ofstream(tmp_ / "mine" / "notes.txt") << "keep me";
  try {
    WriteSurface(MakeSurface(true), tmp_ / "mine");
    FAIL() << "replaced a directory with foreign files";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("holds 'notes.txt'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Names(tmp_ / "mine"), std::set<std::string>{"notes.txt"});
  EXPECT_EQ(Names(tmp_.path()), std::set<std::string>{"mine"});
}

TEST_F(SurfaceIo, AnIncompleteSurfaceWritesNothing) {
  Surface s = MakeSurface(true);
  s.height.release();
  try {
    WriteSurface(s, tmp_ / "out");
    FAIL() << "wrote a surface without height";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("surface 's1': height is missing"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::is_empty(tmp_.path()));
}

TEST_F(SurfaceIo, BadFilesAreSampleErrorsNamingTheFile) {
  fs::create_directories(tmp_ / "d");
  EXPECT_NE(SampleErrorOf(tmp_ / "d").find("sample 's1': no albedo.npy"), std::string::npos);
  const Surface s = MakeSurface(true);
  WriteNpy(tmp_ / "d" / "albedo.npy", s.albedo);
  WriteNpy(tmp_ / "d" / "normal.npy", s.height);  // one channel
  EXPECT_NE(SampleErrorOf(tmp_ / "d").find("normal.npy has 1 channels, expected 3"), std::string::npos)
      << SampleErrorOf(tmp_ / "d");
  WriteNpy(tmp_ / "d" / "normal.npy", MakeSurface(true, 12, 15).normal);
  EXPECT_NE(SampleErrorOf(tmp_ / "d").find("normal.npy is 15 x 12, albedo.npy 16 x 12"),
            std::string::npos)
      << SampleErrorOf(tmp_ / "d");
  fs::remove(tmp_ / "d" / "normal.npy");
  std::ofstream(tmp_ / "d" / "mask.png") << "not a png";
  EXPECT_NE(SampleErrorOf(tmp_ / "d").find("mask.png"), std::string::npos);
}

}  // namespace
}  // namespace textile::io
