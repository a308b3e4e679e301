// textile-web: the catalogue in a browser (docs/web.md): a page and a JSON API over HTTP on the
// query and render services.
//   textile-web --query HOST:PORT --render HOST:PORT --listen HOST:PORT [--metrics-listen HOST:PORT]
//       [--access-log FILE|-] [--tls ...] [--token-file FILE]
// Prints `listening on HOST:PORT` (port 0 picks a free one); on SIGTERM (or SIGINT) it stops
// accepting, finishes the requests in flight and exits 0.
#include <csignal>
#include <iostream>

#include <CLI/CLI.hpp>

#include "indexer/serving/channel_credentials.h"
#include "indexer/serving/grpc_server.h"
#include "indexer/serving/telemetry.h"
#include "query/web/api_gateway.h"
#include "query/web/web_server.h"

using namespace textile;

int main(int argc, char** argv) {
  // Before any thread exists, so sigwait below alone receives SIGTERM.
  serving::BlockTerminationSignals();
  CLI::App app{"textile-web: the catalogue browser and a JSON API on textile-query-server and "
               "textile-render-server. Prints 'listening on HOST:PORT' once it serves; SIGTERM "
               "finishes the requests in flight and exits 0."};
  std::string query, render;
  web::WebServerOptions options;
  serving::TelemetryOptions telemetry_options;
  serving::ClientSecurityOptions security;
  double timeout_s = 60;
  app.add_option("--query", query, "textile-query-server's HOST:PORT")->required();
  app.add_option("--render", render, "textile-render-server's HOST:PORT")->required();
  app.add_option("--listen", options.listen, "HOST:PORT to serve HTTP on (port 0: a free port)")
      ->capture_default_str();
  app.add_option("--max-upload-bytes", options.max_body_bytes, "largest request body (larger: 413)")
      ->check(CLI::Range(size_t(1024), size_t(1) << 30))
      ->capture_default_str();
  app.add_option("--threads", options.threads, "requests handled at a time")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--backend-timeout-seconds", timeout_s, "deadline of each call to a backend")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  // The same client flags as textile-query: TLS, client certificate, token (to both backends).
  serving::AddClientSecurityFlags(app, &security);
  serving::AddTelemetryFlags(app, &telemetry_options);
  CLI11_PARSE(app, argc, argv);

  try {
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(64 << 20);  // render PNGs
    args.SetMaxSendMessageSize(int(options.max_body_bytes) + (1 << 20));
    web::ApiGateway gateway(serving::CreateChannel(query, security, args),
                            serving::CreateChannel(render, security, args), timeout_s);
    serving::Telemetry telemetry(telemetry_options);
    telemetry.AddGauge("textile_resident_bytes", "Resident memory of the process",
                       [] { return double(serving::ProcessResidentBytes()); });
    web::WebServer server(options, gateway, telemetry);
    const std::string metrics = telemetry.Start();
    const std::string address = server.Start();
    std::cout << "listening on " << address << "\n"
              << (metrics.empty() ? "" : "metrics on " + metrics + "\n") << std::flush;
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    int signal = 0;
    sigwait(&set, &signal);
    std::cerr << "textile-web: " << (signal == SIGTERM ? "SIGTERM" : "SIGINT")
              << ", finishing the requests in flight\n";
    server.Stop();
  } catch (const std::invalid_argument& e) {
    std::cerr << "textile-web: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
