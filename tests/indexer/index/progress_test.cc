#include "indexer/index/progress.h"

#include <algorithm>
#include <cstdio>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "indexer/index/work_result.h"

namespace textile::index {
namespace {

std::string Drain(std::FILE* f) {
  std::rewind(f);
  std::string text;
  char buffer[512];
  while (std::fgets(buffer, sizeof(buffer), f)) text += buffer;
  return text;
}

TEST(Progress, LineShowsDoneRateEtaAndFailures) {
  std::FILE* out = std::tmpfile();
  Progress progress(10, out, std::chrono::milliseconds(0));
  progress.Add(false, false);
  progress.Add(true, false);
  progress.Add(false, true);
  const std::string line = progress.Line();
  EXPECT_NE(line.find("3/10 samples (30.0%)"), std::string::npos) << line;
  EXPECT_NE(line.find("samples/s"), std::string::npos);
  EXPECT_NE(line.find("ETA "), std::string::npos);
  EXPECT_NE(line.find("1 failed"), std::string::npos);
  EXPECT_NE(line.find("1 skipped"), std::string::npos);
  std::fclose(out);
}

TEST(Progress, PrintsAtMostOncePerInterval) {
  std::FILE* out = std::tmpfile();
  Progress progress(100, out, std::chrono::milliseconds(200));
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

TEST(WorkResult, SerializeRoundTrips) {
  WorkResult r;
  r.index = 42;
  r.status = WorkStatus::kFailed;
  r.stage = "read";
  r.cause = "missing image img1.png";
  r.content_hash = "fnv1a64:0123456789abcdef";
  r.pixels = 4096;
  r.rank = 3;
  r.times.features_ms = 12.5;
  r.records = std::string("\0binary\xff", 8);
  const WorkResult back = WorkResult::Parse(r.Serialize());
  EXPECT_EQ(back.index, 42);
  EXPECT_EQ(back.status, WorkStatus::kFailed);
  EXPECT_EQ(back.cause, r.cause);
  EXPECT_EQ(back.content_hash, r.content_hash);
  EXPECT_EQ(back.rank, 3);
  EXPECT_DOUBLE_EQ(back.times.features_ms, 12.5);
  EXPECT_EQ(back.records, r.records);
  EXPECT_THROW(WorkResult::Parse(r.Serialize().substr(0, 30)), std::runtime_error);
}

}  // namespace
}  // namespace textile::index
