#include "indexer/serving/grpc_server.h"

#include <pthread.h>

#include <csignal>
#include <iostream>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include "indexer/core/check_option.h"
#include "indexer/serving/host_port.h"
#include "indexer/serving/request_interceptor.h"

namespace textile::serving {
namespace {

sigset_t TerminationSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  return set;
}

}  // namespace

void BlockTerminationSignals() {
  const sigset_t set = TerminationSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

void AddServeFlags(CLI::App& app, ServeOptions* options) {
  app.add_option("--listen", options->listen, "HOST:PORT to serve on (port 0: a free port)")
      ->capture_default_str();
  app.add_option("--max-request-bytes", options->max_request_bytes,
                 "largest request accepted (larger: RESOURCE_EXHAUSTED)")
      ->check(CLI::Range(1024, 1 << 30))
      ->capture_default_str();
  app.add_option("--max-call-seconds", options->max_call_s,
                 "longest a call may run, the client's deadline or not (then DEADLINE_EXCEEDED)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--drain-seconds", options->drain_s, "on SIGTERM, how long calls in flight may take")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  AddServerSecurityFlags(app, &options->security);
  AddTelemetryFlags(app, &options->telemetry);
}

void ServeOptions::Check() const {
  CheckOption(max_request_bytes >= 1, "ServeOptions", "max_request_bytes", max_request_bytes,
              "at least 1");
  CheckOption(max_streams_per_connection >= 1, "ServeOptions", "max_streams_per_connection",
              max_streams_per_connection, "at least 1");
  CheckOption(max_call_s > 0, "ServeOptions", "max_call_s", max_call_s, "more than 0");
  CheckOption(drain_s >= 0, "ServeOptions", "drain_s", drain_s, "0 or more");
  MakeServerSecurity(security, SplitHostPort(listen).first);
}

int ServeUntilSignal(const std::vector<grpc::Service*>& services, const ServeOptions& options,
                     const std::function<void()>& before_drain) {
  const std::string log = options.name.empty() ? "" : options.name + ": ";
  std::string host, metrics_address;
  ServerSecurity security;
  std::unique_ptr<Telemetry> own_telemetry;
  Telemetry* telemetry = options.metrics;
  try {
    host = SplitHostPort(options.listen).first;
    security = MakeServerSecurity(options.security, host);
    if (!telemetry) telemetry = (own_telemetry = std::make_unique<Telemetry>(options.telemetry)).get();
    metrics_address = telemetry->Start();
  } catch (const std::invalid_argument& e) {
    std::cerr << log << e.what() << "\n";
    return 2;
  }
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(options.listen, security.credentials, &port);
  builder.SetMaxReceiveMessageSize(options.max_request_bytes);
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, options.max_streams_per_connection);
  for (grpc::Service* service : services) builder.RegisterService(service);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(std::make_unique<RequestInterceptorFactory>(*telemetry));
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    std::cerr << log << "cannot listen on " << options.listen << "\n";
    return 2;
  }
  auto* health = server->GetHealthCheckService();
  health->SetServingStatus(options.serving);
  for (const std::string& name : options.health_services) health->SetServingStatus(name, options.serving);
  if (options.on_serving) options.on_serving(health);
  std::cerr << log << security.description << "\n";
  // One write, so a reader waiting for the first line finds the second with it.
  std::cout << "listening on " << host << ":" << port << "\n"
            << (metrics_address.empty() ? "" : "metrics on " + metrics_address + "\n") << std::flush;

  // SIGTERM / SIGINT: stop accepting, let the calls in flight finish, return 0.
  const sigset_t set = TerminationSignals();
  int signal = 0;
  sigwait(&set, &signal);
  std::cerr << log << (signal == SIGTERM ? "SIGTERM" : "SIGINT") << ", draining calls in flight\n";
  health->SetServingStatus(false);
  if (before_drain) before_drain();
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(int64_t(options.drain_s * 1000)));
  server->Wait();
  if (security.tokens)
    std::cerr << log << security.tokens->accepted() << " calls with an accepted token, "
              << security.tokens->refused() << " refused (UNAUTHENTICATED)\n";
  return 0;
}

}  // namespace textile::serving
