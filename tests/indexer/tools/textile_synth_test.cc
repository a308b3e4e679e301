#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/testing/command_runner.h"
#include "tests/testing/read_file.h"
#include "tests/testing/temp_dir.h"

namespace {
namespace fs = std::filesystem;

const std::string kBinary = TEXTILE_BINARY_DIR "/bin/textile-synth";

struct Result {
  int code;
  std::string output;  // stdout and stderr
};

// A crash (signal) or a hang fails the calling test whatever exit status it expects.
Result RunSynth(const std::string& args) {
  textile::testing::CommandOptions options;
  options.merge_stderr = true;
  const auto r = textile::testing::RunShellCommand(kBinary + " " + args, options);
  EXPECT_FALSE(r.crashed() || r.timed_out) << r.Describe() << "\n" << r.out;
  return {r.exit_code, r.out};
}

int CountLines(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) n += !line.empty();
  return n;
}

TEST(SynthCli, HelpListsTheOptions) {
  const Result r = RunSynth("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* option :
       {"--out", "--seed", "--size", "--weaves", "--classes", "--rotations", "--random-rotations",
        "--lights", "--tilt-slant", "--light-file", "--slant", "--noise", "--no-shadows",
        "--specular", "--random-intensities", "--default-catalogue", "herringbone"})
    EXPECT_NE(r.output.find(option), std::string::npos) << option;
}

struct BadCase {
  const char* args;
  const char* message;
};

class SynthCliErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(SynthCliErrors, ExitNonZeroWithAClearMessage) {
  const textile::testing::TempDir temp("synth_cli_bad");
  const fs::path out = temp / "out";
  const Result r = RunSynth("--out " + out.string() + " " + GetParam().args);
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find(GetParam().message), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "manifest.jsonl"));
}

INSTANTIATE_TEST_SUITE_P(
    BadArguments, SynthCliErrors,
    ::testing::Values(
        BadCase{"--weaves plain,zigzag", "unknown weave 'zigzag'"},
        BadCase{"--size 4", "minimum size is 8"}, BadCase{"--size 64x", "expected N or WxH"},
        BadCase{"--slant 95", "outside (0, 90)"}, BadCase{"--slant 0", "outside (0, 90)"},
        BadCase{"--tilt-slant \"0,45;90,100\"", "outside (0, 90)"},
        BadCase{"--light-vectors \"0,0,1;0,0,0\"", "zero"},
        BadCase{"--light-file /nonexistent/light_directions.txt", "cannot open"},
        BadCase{"--lights 4 --tilt-slant \"0,45\"", "excludes"},
        BadCase{"--rotations 0,abc", "'abc' is not a number"},
        BadCase{"--rotations 0,30x", "'30x' is not a number"},
        BadCase{"--light-vectors \"0,0,1x\"", "'1x' is not a number"},
        BadCase{"--size 64x64y", "expected N or WxH"}, BadCase{"--noise 0.1x", "--noise"},
        BadCase{"--noise -0.1", "--noise must be in [0, 1)"}, BadCase{"--classes 0", "--classes"},
        BadCase{"--specular-model mirror", "unknown specular model"}));

TEST(SynthCli, MissingOutIsAnError) {
  const Result r = RunSynth("--size 16");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("--out is required"), std::string::npos) << r.output;
}

TEST(SynthCli, WritesTheRequestedCatalogue) {
  const textile::testing::TempDir temp("synth_cli_small");
  const fs::path out = temp / "out";
  const Result r =
      RunSynth("--out " + out.string() +
               " --size 32x24 --weaves plain,rib_weft --classes 3 --rotations 0,45 --lights 5 "
               "--slant 30 --noise 0.001 --no-shadows --specular 0.05 --seed 9");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(CountLines(out / "manifest.jsonl"), 6);
  EXPECT_NE(r.output.find("[6/6]"), std::string::npos) << r.output;  // a progress line per sample
  EXPECT_NE(r.output.find("wrote 6 samples (3 classes"), std::string::npos) << r.output;
  EXPECT_EQ(CountLines(out / "c02_plain/r01/light_directions.txt"), 5);
  EXPECT_TRUE(fs::exists(out / "c01_rib_weft/r00/005.png"));
}

TEST(SynthCli, DefaultCatalogueHas18Samples) {
  const textile::testing::TempDir temp("synth_cli_default");
  const fs::path out = temp / "out";
  const Result r = RunSynth("--out " + out.string() + " --default-catalogue");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(CountLines(out / "manifest.jsonl"), 18);
  EXPECT_EQ(CountLines(out / "c00_plain/r00/filenames.txt"), 4);
  EXPECT_NE(r.output.find("wrote 18 samples (6 classes, 128x128, 4 lights)"), std::string::npos)
      << r.output;
}

TEST(SynthCli, PeriodicFitsTheTile) {
  const textile::testing::TempDir temp("synth_cli_periodic");
  const fs::path out = temp / "out";
  const Result r = RunSynth("--out " + out.string() +
                            " --size 64 --weaves satin_5 --classes 1 --rotations 0,10 --periodic");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string a = textile::testing::ReadFile(out / "c00_satin_5/r00/synth.json"),
                    b = textile::testing::ReadFile(out / "c00_satin_5/r01/synth.json");
  EXPECT_NE(a.find("\"periodic\": true"), std::string::npos) << a;
  EXPECT_NE(b.find("\"periodic\": false"), std::string::npos);  // rotated: not a tile any more
}

TEST(SynthCli, WarnsWhenImagesSaturate) {
  const textile::testing::TempDir temp("synth_cli_bright");
  const fs::path out = temp / "out";
  const Result r =
      RunSynth("--out " + out.string() + " --size 16 --weaves plain --classes 1 --albedo-scale 3");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: c00_plain_r00"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--albedo-scale"), std::string::npos) << r.output;
}

TEST(SynthCli, TakesLightsFromADiligentFile) {
  // Real DiLiGenT lights (96, with intensities): skipped without ../shared/data/diligent, failed
  // when that directory is there without the ball's light files.
  const fs::path diligent = "../shared/data/diligent";
  if (!fs::is_directory(diligent)) GTEST_SKIP() << diligent << " absent";
  const fs::path lights = diligent / "ballPNG/light_directions.txt";
  ASSERT_TRUE(fs::exists(lights)) << lights << " missing";
  ASSERT_TRUE(fs::exists(lights.parent_path() / "light_intensities.txt"));
  const textile::testing::TempDir temp("synth_cli_diligent");
  const fs::path out = temp / "out";
  const Result r =
      RunSynth("--out " + out.string() + " --size 16 --weaves satin --classes 1 --light-file " +
               lights.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(CountLines(out / "c00_satin_5/r00/light_directions.txt"), 96);
  std::ifstream written(out / "c00_satin_5/r00/light_intensities.txt"),
      source(lights.parent_path() / "light_intensities.txt");
  double a, b;
  written >> a;
  source >> b;
  EXPECT_NEAR(a, b, 1e-6);  // the file's intensities travel with its directions
}

}  // namespace
