// textile-synth --calibration-only renders a rig's chrome and matte spheres with the true lights;
// textile-calibrate must recover them: directions within 0.5 deg mean and 1 deg worst,
// intensities within 2 %, from a noisy off-centre capture, with and without mask.png.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/command_runner.h"
#include "tests/testing/temp_dir.h"

namespace {
namespace fs = std::filesystem;

const std::string kBin = TEXTILE_BINARY_DIR "/bin/";

struct Result {
  int code;
  std::string output;
};

Result RunTool(const std::string& command) {
  textile::testing::CommandOptions options;
  options.merge_stderr = true;
  const auto r = textile::testing::RunShellCommand(command, options);
  EXPECT_FALSE(r.crashed() || r.timed_out) << r.Describe() << "\n" << r.out;
  return {r.exit_code, r.out};
}

std::vector<std::vector<double>> ReadTriples(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::vector<double> row(3);
    if (fields >> row[0] >> row[1] >> row[2]) rows.push_back(row);
  }
  return rows;
}

class CalibrateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    temp_ = new textile::testing::TempDir("textile_calibrate");
    // 20 lights on three rings with random RGB intensities, a 400 px capture, noise 0.005.
    const Result r = RunTool(kBin + "textile-synth --out " + (*temp_ / "rig").string() +
                         " --calibration-only --calibration-size 400 --random-intensities"
                         " --noise 0.005 --seed 5 --tilt-slant \"0,15;90,15;180,15;270,15;"
                         "30,35;75,35;120,35;165,35;210,35;255,35;300,35;345,35;"
                         "0,55;45,55;90,55;135,55;180,55;225,55;270,55;315,55\"");
    ASSERT_EQ(r.code, 0) << r.output;
  }
  static void TearDownTestSuite() { delete temp_; }

  static fs::path Rig() { return *temp_ / "rig" / "calibration"; }

  // Runs textile-calibrate on the captures under `dir` and checks what it wrote against the truth.
  static void ExpectAccurate(const fs::path& dir, const fs::path& out) {
    const Result r = RunTool(kBin + "textile-calibrate --chrome " + (dir / "chrome").string() +
                         " --matte " + (dir / "matte").string() + " --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    const auto truth = ReadTriples(Rig() / "light_directions.txt");
    const auto found = ReadTriples(out / "light_directions.txt");
    ASSERT_EQ(found.size(), truth.size());
    double sum = 0, worst = 0;
    for (size_t i = 0; i < truth.size(); ++i) {
      double dot = 0;
      for (int k = 0; k < 3; ++k) dot += truth[i][k] * found[i][k];
      const double angle = std::acos(std::min(1.0, dot)) * 180 / M_PI;
      sum += angle;
      worst = std::max(worst, angle);
    }
    EXPECT_LT(sum / truth.size(), 0.5);
    EXPECT_LT(worst, 1.0);
    const auto e_truth = ReadTriples(Rig() / "light_intensities.txt");
    const auto e_found = ReadTriples(out / "light_intensities.txt");
    ASSERT_EQ(e_found.size(), e_truth.size());
    double mean_truth = 0, mean_found = 0;
    for (size_t i = 0; i < e_truth.size(); ++i)
      for (int c = 0; c < 3; ++c) mean_truth += e_truth[i][c], mean_found += e_found[i][c];
    EXPECT_NEAR(mean_found / (3 * e_found.size()), 1.0, 1e-4);  // relative: mean 1
    for (size_t i = 0; i < e_truth.size(); ++i)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(e_found[i][c] / mean_found, e_truth[i][c] / mean_truth,
                    0.02 * e_truth[i][c] / mean_truth) << "light " << i + 1 << " channel " << c;
    const nlohmann::json report = nlohmann::json::parse(std::ifstream(out / "calibration.json"));
    EXPECT_EQ(report["lights"].size(), truth.size());
    EXPECT_TRUE(report["lights"][0]["highlight"].contains("saturated_pixels"));
    EXPECT_TRUE(fs::file_size(out / "highlights.png") > 1000);
  }

  static textile::testing::TempDir* temp_;
};
textile::testing::TempDir* CalibrateCli::temp_ = nullptr;

TEST_F(CalibrateCli, RecoversTheLightsWithMasks) { ExpectAccurate(Rig(), *temp_ / "with_masks"); }

TEST_F(CalibrateCli, RecoversTheLightsFindingTheSpheres) {
  const fs::path copy = *temp_ / "no_masks";
  fs::copy(Rig(), copy, fs::copy_options::recursive);
  fs::remove(copy / "chrome" / "mask.png");
  fs::remove(copy / "matte" / "mask.png");
  ExpectAccurate(copy, *temp_ / "found");
}

TEST_F(CalibrateCli, RefusesABadImageNamingItAndWritesNoLightFile) {
  const fs::path copy = *temp_ / "bad";
  fs::copy(Rig(), copy, fs::copy_options::recursive);
  // A capture with the light off: the matte sphere's 001.png stands in for the chrome's 003.png.
  fs::copy_file(copy / "matte" / "001.png", copy / "chrome" / "003.png",
                fs::copy_options::overwrite_existing);
  const fs::path out = *temp_ / "bad_out";
  const Result r = RunTool(kBin + "textile-calibrate --chrome " + (copy / "chrome").string() +
                       " --out " + out.string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("chrome/003.png: refused:"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "light_directions.txt"));
  EXPECT_TRUE(fs::exists(out / "calibration.json"));
}

TEST_F(CalibrateCli, NamesAMissingDirectory) {
  const Result r = RunTool(kBin + "textile-calibrate --chrome " + (*temp_ / "nowhere").string() +
                       " --out " + (*temp_ / "x").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("nowhere/filenames.txt: cannot be read"), std::string::npos) << r.output;
}

}  // namespace
