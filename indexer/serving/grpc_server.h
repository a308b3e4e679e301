#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include "indexer/serving/server_credentials.h"
#include "indexer/serving/telemetry.h"

namespace textile::serving {

// Blocks SIGTERM and SIGINT in the calling thread and every thread it starts later, so that
// ServeUntilSignal's waiter receives them. Call first in main, before any thread exists.
void BlockTerminationSignals();

// What every textile server does the same way (docs/operations.md, "Who may call" and "Limits").
struct ServeOptions {
  std::string name;                         // the program, for its log lines
  std::string listen = "127.0.0.1:0";       // HOST:PORT; port 0 picks a free one
  int max_request_bytes = 1 << 20;          // larger requests: RESOURCE_EXHAUSTED
  int max_streams_per_connection = 64;      // calls one connection may have open at once
  double max_call_s = 120;                  // a call's longest run, client deadline or not (CallDeadline)
  double drain_s = 30;                      // in-flight calls get this long after SIGTERM
  std::vector<std::string> health_services;  // names reported besides "" (the server as a whole)
  bool serving = true;                      // their health status: SERVING or NOT_SERVING
  // Called once the server serves, with its health service, for a server whose state changes
  // later (a store that breaks: NOT_SERVING). Valid until ServeUntilSignal returns.
  std::function<void(grpc::HealthCheckServiceInterface*)> on_serving;
  ServerSecurityOptions security;
  TelemetryOptions telemetry;  // --metrics-listen, --access-log
  // Where the calls are counted and logged, with the server's own figures added (AddGauge);
  // null: ServeUntilSignal makes one from `telemetry` with the request figures alone.
  Telemetry* metrics = nullptr;

  // Throws std::invalid_argument naming the bad field, or the cause when ServeUntilSignal would
  // refuse the options (a bad address, refused security flags): lets a server that loads for
  // long fail first.
  void Check() const;
};

// --listen, --max-request-bytes, --max-call-seconds, --drain-seconds, the security flags
// (AddServerSecurityFlags) and the telemetry flags (AddTelemetryFlags), bound to *options with its current values as the defaults.
void AddServeFlags(CLI::App& app, ServeOptions* options);

// Serves `services` (with the grpc.health.v1 health service and server reflection) on
// options.listen with the credentials of options.security, prints "listening on HOST:PORT" with
// the real port once it serves (then "metrics on HOST:PORT" when --metrics-listen is given;
// every call counted, timed and logged by RequestInterceptorFactory), and returns 0 after SIGTERM or SIGINT, when the calls in flight
// have finished (or drain_s passed); before_drain runs first (health NOT_SERVING is set by then).
// Returns 2, with the cause on stderr, when the security options are refused or an address
// cannot be bound.
int ServeUntilSignal(const std::vector<grpc::Service*>& services, const ServeOptions& options,
                     const std::function<void()>& before_drain = {});

}  // namespace textile::serving
