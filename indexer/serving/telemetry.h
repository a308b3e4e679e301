#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include "indexer/serving/access_log.h"

namespace textile::serving {

class MetricsEndpoint;

// What an operator watches a server by (docs/operations.md, "Metrics"):
//   --metrics-listen HOST:PORT   GET /metrics in the Prometheus text format (port 0: a free port)
//   --access-log FILE|-          one JSON line per request (AccessLog)
struct TelemetryOptions {
  std::string metrics_listen;
  std::string access_log;
};

void AddTelemetryFlags(CLI::App& app, TelemetryOptions* options);

// A server's metrics registry and access log. Every request is counted by RequestStarted and
// Record (the gRPC servers' interceptor, RequestInterceptorFactory; textile-web's HTTP handlers):
//   textile_requests_total{service,method,code}          counter
//   textile_request_duration_seconds{service,method}     histogram (seconds, 1 ms .. 60 s)
//   textile_requests_in_flight                           gauge
//   textile_requests_rejected_total{service,method}      counter: refused for load or size
//                                                        (RESOURCE_EXHAUSTED; HTTP 413, 429)
// plus the server's own figures, read at each scrape (AddGauge, AddCounter). Thread-safe.
class Telemetry {
 public:
  // Opens the access log (throws std::invalid_argument naming it when it cannot).
  explicit Telemetry(const TelemetryOptions& options);
  ~Telemetry();

  // A figure read from `value` when /metrics is scraped: a gauge, or a counter (a total that
  // only grows, the name ending in _total). Call before Start.
  void AddGauge(const std::string& name, const std::string& help, std::function<double()> value);
  void AddCounter(const std::string& name, const std::string& help, std::function<double()> value);

  // Serves /metrics on options.metrics_listen (nothing when it is empty) and returns the
  // address bound ("" without), for the line "metrics on HOST:PORT". Throws
  // std::invalid_argument naming the address when it cannot be bound.
  std::string Start();

  void RequestStarted() { ++in_flight_; }
  // One request finished: counted, timed, logged. Pair with one RequestStarted.
  void Record(const RequestRecord& record);

  // The text /metrics answers (the callbacks read now).
  std::string Exposition();

  // A fresh random request id (16 hex digits), or `offered` when it is a usable one (1 to 64
  // characters of [A-Za-z0-9._-]): a caller's id is kept, so one id follows a request from
  // textile-web into the gRPC servers.
  static std::string RequestId(const std::string& offered = "");

 private:
  struct Reading {
    prometheus::Gauge* gauge = nullptr;
    prometheus::Counter* counter = nullptr;
    std::function<double()> value;
  };

  TelemetryOptions options_;
  std::shared_ptr<prometheus::Registry> registry_ = std::make_shared<prometheus::Registry>();
  prometheus::Family<prometheus::Counter>& requests_;
  prometheus::Family<prometheus::Histogram>& durations_;
  prometheus::Family<prometheus::Counter>& rejected_;
  prometheus::Gauge& in_flight_gauge_;
  std::atomic<int64_t> in_flight_{0};
  std::mutex readings_mutex_;  // one scrape at a time reads the callbacks
  std::vector<Reading> readings_;
  AccessLog access_log_;
  std::unique_ptr<MetricsEndpoint> endpoint_;
};

// The process's resident set size in bytes (/proc/self/statm), 0 where it cannot be read.
int64_t ProcessResidentBytes();

}  // namespace textile::serving
