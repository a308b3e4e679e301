#include "indexer/serving/telemetry.h"

#include <unistd.h>

#include <fstream>
#include <random>
#include <sstream>

#include <prometheus/text_serializer.h>

#include "indexer/serving/metrics_endpoint.h"

namespace textile::serving {
namespace {

// 1 ms .. 60 s: a health check to a long render or an uploaded capture's search.
const prometheus::Histogram::BucketBoundaries kDurationBuckets = {
    0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60};

bool Rejected(const std::string& code) {
  return code == "RESOURCE_EXHAUSTED" || code == "413" || code == "429";
}

}  // namespace

void AddTelemetryFlags(CLI::App& app, TelemetryOptions* options) {
  app.add_option("--metrics-listen", options->metrics_listen,
                 "HOST:PORT serving GET /metrics in the Prometheus text format (port 0: a free port)");
  app.add_option("--access-log", options->access_log,
                 "append one JSON line per request to FILE ('-': stdout)");
}

Telemetry::Telemetry(const TelemetryOptions& options)
    : options_(options),
      requests_(prometheus::BuildCounter()
                    .Name("textile_requests_total")
                    .Help("Requests answered, by service, method and status code")
                    .Register(*registry_)),
      durations_(prometheus::BuildHistogram()
                     .Name("textile_request_duration_seconds")
                     .Help("Time from a request's arrival to its status, by service and method")
                     .Register(*registry_)),
      rejected_(prometheus::BuildCounter()
                    .Name("textile_requests_rejected_total")
                    .Help("Requests refused for load or size (RESOURCE_EXHAUSTED, HTTP 413 or 429)")
                    .Register(*registry_)),
      in_flight_gauge_(prometheus::BuildGauge()
                           .Name("textile_requests_in_flight")
                           .Help("Requests arrived and not yet answered")
                           .Register(*registry_)
                           .Add({})),
      access_log_(options.access_log) {}

Telemetry::~Telemetry() = default;

void Telemetry::AddGauge(const std::string& name, const std::string& help, std::function<double()> value) {
  auto& gauge = prometheus::BuildGauge().Name(name).Help(help).Register(*registry_).Add({});
  std::lock_guard<std::mutex> lock(readings_mutex_);
  readings_.push_back({&gauge, nullptr, std::move(value)});
}

void Telemetry::AddCounter(const std::string& name, const std::string& help, std::function<double()> value) {
  auto& counter = prometheus::BuildCounter().Name(name).Help(help).Register(*registry_).Add({});
  std::lock_guard<std::mutex> lock(readings_mutex_);
  readings_.push_back({nullptr, &counter, std::move(value)});
}

std::string Telemetry::Start() {
  if (options_.metrics_listen.empty()) return "";
  endpoint_ = std::make_unique<MetricsEndpoint>(options_.metrics_listen, [this] { return Exposition(); });
  return endpoint_->address();
}

void Telemetry::Record(const RequestRecord& record) {
  --in_flight_;
  requests_.Add({{"service", record.service}, {"method", record.method}, {"code", record.code}})
      .Increment();
  durations_.Add({{"service", record.service}, {"method", record.method}}, kDurationBuckets)
      .Observe(record.ms / 1000);
  if (Rejected(record.code))
    rejected_.Add({{"service", record.service}, {"method", record.method}}).Increment();
  access_log_.Write(record);
}

std::string Telemetry::Exposition() {
  {
    std::lock_guard<std::mutex> lock(readings_mutex_);
    in_flight_gauge_.Set(double(in_flight_.load()));
    for (Reading& r : readings_) {
      const double value = r.value();
      if (r.gauge) r.gauge->Set(value);
      // A counter only grows: it takes the source's total when that is higher.
      if (r.counter && value > r.counter->Value()) r.counter->Increment(value - r.counter->Value());
    }
  }
  std::ostringstream out;
  prometheus::TextSerializer().Serialize(out, registry_->Collect());
  return out.str();
}

std::string Telemetry::RequestId(const std::string& offered) {
  bool usable = !offered.empty() && offered.size() <= 64;
  for (char c : offered)
    usable = usable && (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-');
  if (usable) return offered;
  thread_local std::mt19937_64 random{std::random_device{}()};
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(random()));
  return text;
}

int64_t ProcessResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  int64_t pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0;
  return resident * sysconf(_SC_PAGESIZE);
}

}  // namespace textile::serving
