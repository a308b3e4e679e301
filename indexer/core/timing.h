#pragma once

#include <chrono>
#include <cstdint>

namespace textile {

using SteadyClock = std::chrono::steady_clock;

// Milliseconds elapsed since `start` (steady clock: per-stage timings).
inline double MsSince(SteadyClock::time_point start) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - start).count();
}

// Wall-clock time as Unix milliseconds (records' timestamps).
inline int64_t UnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace textile
