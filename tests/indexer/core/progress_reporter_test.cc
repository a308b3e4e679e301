#include "indexer/core/progress_reporter.h"

#include <algorithm>
#include <cstdio>
#include <regex>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace textile {
namespace {

std::string Drain(std::FILE* f) {
  std::rewind(f);
  std::string text;
  char buffer[512];
  while (std::fgets(buffer, sizeof(buffer), f)) text += buffer;
  return text;
}

TEST(ProgressReporter, LineShowsDoneRateEtaAndFailures) {
  std::FILE* out = std::tmpfile();
  ProgressReporter progress("textile-index", 10, out, std::chrono::milliseconds(0));
  progress.Add(false, false);
  progress.Add(true, false);
  progress.Add(false, true);
  const std::string line = progress.Line();
  EXPECT_EQ(line.rfind("textile-index: 3/10 samples (30.0%), ", 0), 0u) << line;
  EXPECT_NE(line.find("samples/s"), std::string::npos);
  EXPECT_NE(line.find("ETA "), std::string::npos);
  EXPECT_NE(line.find("1 failed"), std::string::npos);
  EXPECT_NE(line.find("1 skipped"), std::string::npos);
  std::fclose(out);
}

TEST(ProgressReporter, PrintsAtMostOncePerInterval) {
  std::FILE* out = std::tmpfile();
  ProgressReporter progress("textile-features", 100, out, std::chrono::milliseconds(200));
  for (int i = 0; i < 50; ++i) {
    progress.Add(false, false);
    progress.MaybePrint();
  }
  EXPECT_EQ(Drain(out), "");  // well within the first interval
  std::this_thread::sleep_for(std::chrono::milliseconds(220));
  progress.MaybePrint();
  progress.MaybePrint();
  const std::string text = Drain(out);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  std::fclose(out);
}

// The exact line other tests and users grep (docs/indexing.md): every field, in order.
TEST(ProgressReporter, KeepsTextileIndexFormat) {
  std::FILE* out = std::tmpfile();
  ProgressReporter progress("textile-index", 18, out, std::chrono::milliseconds(0));
  for (int i = 0; i < 18; ++i) progress.Add(i == 4, i == 7);
  progress.PrintNow();
  const std::string text = Drain(out);
  const std::regex format(
      R"(textile-index: 18/18 samples \(100\.0%\), [0-9]+\.[0-9]{2} samples/s, ETA 0 s, 1 failed, 1 skipped\n)");
  EXPECT_TRUE(std::regex_match(text, format)) << text;
  std::fclose(out);
}

TEST(ProgressReporter, EtaFollowsTheRate) {
  std::FILE* out = std::tmpfile();
  ProgressReporter progress("t", 4, out, std::chrono::milliseconds(0));
  EXPECT_NE(progress.Line().find("ETA -,"), std::string::npos) << progress.Line();  // no rate yet
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  progress.Add();
  // One item in >= 0.1 s: at most 10 items/s, so the 3 left take >= 0.3 s, shown rounded up.
  const std::string line = progress.Line();
  EXPECT_EQ(line.find("ETA 0 s"), std::string::npos) << line;
  EXPECT_NE(line.find("1/4 samples (25.0%)"), std::string::npos) << line;
  std::fclose(out);
}

}  // namespace
}  // namespace textile
