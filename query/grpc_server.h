#pragma once

#include <functional>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

namespace textile::query {

// Blocks SIGTERM and SIGINT in the calling thread and every thread it starts later, so that
// ServeUntilSignal's waiter receives them. Call first in main, before any thread exists.
void BlockTerminationSignals();

struct ServeOptions {
  std::string listen = "127.0.0.1:50051";  // HOST:PORT; port 0 picks a free one
  int max_message_bytes = 64 << 20;        // larger requests: RESOURCE_EXHAUSTED
  double drain_s = 30;                     // in-flight calls get this long after SIGTERM
  std::vector<std::string> health_services;  // names reported SERVING besides ""
};

// Serves `services` (with the grpc.health.v1 health service and server reflection) on
// options.listen, prints "listening on HOST:PORT" with the real port once it serves, and
// returns 0 after SIGTERM or SIGINT, when the calls in flight have finished (or drain_s
// passed); before_drain runs first (health NOT_SERVING is set by then). Returns 2 when the
// address cannot be bound.
int ServeUntilSignal(const std::vector<grpc::Service*>& services, const ServeOptions& options,
                     const std::function<void()>& before_drain = {});

// "HOST:PORT" -> {HOST, PORT}; throws std::invalid_argument.
std::pair<std::string, int> SplitHostPort(const std::string& address);

}  // namespace textile::query
