#include "indexer/tools/reconstruct_flags.h"

#include <filesystem>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/testing/command_runner.h"

namespace textile::tools {
namespace {

using photometric::Integrator;
using photometric::PsMethod;

photometric::ReconstructOptions Parse(std::vector<std::string> args) {
  CLI::App app;
  photometric::ReconstructOptions options;
  options.ps.method = PsMethod::kLeastSquares;  // overwritten by the defaults
  AddReconstructFlags(app, &options);
  args.insert(args.begin(), "tool");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  app.parse(int(argv.size()), argv.data());
  return options;
}

TEST(ReconstructFlags, DefaultsAreRobustFcAndFifty) {
  const photometric::ReconstructOptions o = Parse({});
  EXPECT_EQ(o.ps.method, PsMethod::kRobust);
  EXPECT_EQ(o.integrator, Integrator::kFrankotChellappa);
  EXPECT_EQ(o.ps.max_condition_number, 50);
  EXPECT_FALSE(o.estimate_intensities);
}

TEST(ReconstructFlags, ParsesEveryFlagAndTheOldSpelling) {
  const photometric::ReconstructOptions o =
      Parse({"--ps-method", "ls", "--integrator", "dct", "--max-condition", "20"});
  EXPECT_EQ(o.ps.method, PsMethod::kLeastSquares);
  EXPECT_EQ(o.integrator, Integrator::kDctPoisson);
  EXPECT_EQ(o.ps.max_condition_number, 20);
  EXPECT_EQ(Parse({"--method", "ls"}).ps.method, PsMethod::kLeastSquares);
  EXPECT_TRUE(Parse({"--estimate-intensities"}).estimate_intensities);
}

TEST(ReconstructFlags, RefusesUnknownNamesAndNumbersWithGarbage) {
  EXPECT_THROW(Parse({"--ps-method", "l1"}), CLI::ValidationError);
  EXPECT_THROW(Parse({"--method", "l1"}), CLI::ValidationError);
  EXPECT_THROW(Parse({"--integrator", "poisson"}), CLI::ValidationError);
  EXPECT_THROW(Parse({"--max-condition", "20x"}), CLI::ParseError);
  EXPECT_THROW(Parse({"--integrate", "dct"}), CLI::ParseError);  // the old name is gone
}

// The three programs that reconstruct show the same flags with the same help and defaults; the
// hidden alias is not shown.
TEST(ReconstructFlags, SameInEveryProgram) {
  const std::filesystem::path bin = std::filesystem::path(TEXTILE_BINARY_DIR) / "bin";
  const std::regex flag_line(
      R"( *(--ps-method|--integrator|--max-condition|--estimate-intensities|--method)\b.*)");
  std::string first;
  for (const char* tool : {"textile-reconstruct", "textile-features", "textile-index"}) {
    const testing::CommandResult help =
        testing::RunCommand({(bin / tool).string(), "--help"}, {.merge_stderr = true});
    EXPECT_TRUE(testing::ExitedWith(help, 0)) << tool << " --help";
    std::string lines;
    std::istringstream in(help.out);
    for (std::string line; std::getline(in, line);)
      if (std::regex_match(line, flag_line)) lines += line + "\n";
    EXPECT_NE(lines.find("--ps-method TEXT:{ls,robust}=robust"), std::string::npos) << tool << lines;
    EXPECT_NE(lines.find("--integrator TEXT:{fc,dct}=fc"), std::string::npos) << tool << lines;
    EXPECT_NE(lines.find("--max-condition FLOAT=50"), std::string::npos) << tool << lines;
    EXPECT_NE(lines.find("--estimate-intensities"), std::string::npos) << tool << lines;
    EXPECT_EQ(lines.find("--method "), std::string::npos) << tool << lines;
    if (first.empty()) first = lines;
    EXPECT_EQ(lines, first) << tool;
  }
}

}  // namespace
}  // namespace textile::tools
