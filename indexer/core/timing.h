#pragma once

#include <chrono>
#include <cstdint>
#include <ctime>

namespace textile {

using SteadyClock = std::chrono::steady_clock;

// Milliseconds elapsed since `start` (steady clock: per-stage timings).
inline double MsSince(SteadyClock::time_point start) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - start).count();
}

// CPU time of the calling thread, milliseconds (CLOCK_THREAD_CPUTIME_ID): what a stage cost on a
// machine shared with other processes, where its wall time also counts their turns.
inline double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

// CPU time of the whole process (every thread, RocksDB's background work included), ms.
inline double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

// Wall and thread-CPU time elapsed since construction (or Restart).
class StageClock {
 public:
  StageClock() { Restart(); }
  void Restart() {
    wall_ = SteadyClock::now();
    cpu_ = ThreadCpuMs();
  }
  double wall_ms() const { return MsSince(wall_); }
  double cpu_ms() const { return ThreadCpuMs() - cpu_; }

 private:
  SteadyClock::time_point wall_;
  double cpu_ = 0;
};

// Wall-clock time as Unix milliseconds (records' timestamps).
inline int64_t UnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace textile
