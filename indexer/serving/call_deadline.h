#pragma once

#include <chrono>

#include <grpcpp/server_context.h>

namespace textile::serving {

// When a call must be given up (on the steady clock, which work loops compare against): the
// client's deadline, but no later than max_call_s after now (ServeOptions::max_call_s), so a
// client that sends no deadline, or a far one, cannot hold a worker forever. max_call_s <= 0: the
// client's deadline alone (time_point::max() when it sent none).
inline std::chrono::steady_clock::time_point CallDeadline(const grpc::ServerContextBase& context,
                                                          double max_call_s) {
  using std::chrono::steady_clock;
  const auto now = steady_clock::now();
  auto deadline = steady_clock::time_point::max();
  const auto client = context.deadline();
  if (client != std::chrono::system_clock::time_point::max())
    deadline = now + std::chrono::duration_cast<steady_clock::duration>(client - std::chrono::system_clock::now());
  if (max_call_s > 0)
    deadline = std::min(deadline, now + std::chrono::duration_cast<steady_clock::duration>(
                                            std::chrono::duration<double>(max_call_s)));
  return deadline;
}

}  // namespace textile::serving
