#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace textile::index {

// Rank 0's progress line on stderr: done/total, samples/s, ETA and failures, printed at most once
// per `interval` so a 10,000-sample job does not flood a Slurm log.
class Progress {
 public:
  explicit Progress(int64_t total, std::FILE* out = stderr,
                    std::chrono::milliseconds interval = std::chrono::milliseconds(1000));

  void Add(bool failed, bool skipped);
  void MaybePrint();       // prints if the interval has passed since the last line
  void PrintNow();
  std::string Line() const;

  int64_t done() const { return done_; }
  double elapsed_s() const;

 private:
  using Clock = std::chrono::steady_clock;
  int64_t total_;
  int64_t done_ = 0, failed_ = 0, skipped_ = 0;
  std::FILE* out_;
  std::chrono::milliseconds interval_;
  Clock::time_point start_, last_print_;
};

}  // namespace textile::index
