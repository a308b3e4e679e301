#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace textile {

// The progress line of every program that loops over samples (textile-index, textile-features,
// textile-reconstruct --list, textile-synth, textile-light-study), on stderr by default:
//   textile-index: 18/18 samples (100.0%), 70.80 samples/s, ETA 0 s, 0 failed, 0 skipped
// printed at most once per `interval` (MaybePrint) so a 10,000-sample job does not flood a Slurm
// log, and once more at the end (PrintNow). Not thread-safe: one thread counts and prints.
class ProgressReporter {
 public:
  // `program` starts the line; `total` items are expected.
  ProgressReporter(std::string program, int64_t total, std::FILE* out = stderr,
                   std::chrono::milliseconds interval = std::chrono::milliseconds(1000));

  void Add(bool failed = false, bool skipped = false);  // one item done
  void set_total(int64_t total) { total_ = total; }     // when known only once work started
  void MaybePrint();  // prints if the interval has passed since the last line (or the start)
  void PrintNow();
  std::string Line() const;

  int64_t total() const { return total_; }
  int64_t done() const { return done_; }
  int64_t failed() const { return failed_; }
  double elapsed_s() const;

 private:
  using Clock = std::chrono::steady_clock;
  std::string program_;
  int64_t total_;
  int64_t done_ = 0, failed_ = 0, skipped_ = 0;
  std::FILE* out_;
  std::chrono::milliseconds interval_;
  Clock::time_point start_, last_print_;
};

}  // namespace textile
