#pragma once

#include <functional>
#include <memory>
#include <string>

#include "indexer/serving/http_listener.h"
#include "indexer/serving/telemetry.h"
#include "query/web/api_gateway.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace textile::web {

struct WebServerOptions {
  std::string listen = "127.0.0.1:8080";  // HOST:PORT; port 0 picks a free one
  size_t max_body_bytes = 32 << 20;       // larger uploads: 413
  int threads = 8;                        // requests handled at a time
};

// textile-web's HTTP face (cpp-httplib): the page and its files from the binary
// (EmbeddedFiles), the JSON API (ApiGateway) under /api/, /healthz. Every request is counted
// and logged by `telemetry` (service "http", method the route, e.g. "GET /api/samples/{id}")
// and answered with its request id in "X-Request-Id" (the caller's when usable).
class WebServer {
 public:
  WebServer(const WebServerOptions& options, ApiGateway& gateway, serving::Telemetry& telemetry);
  ~WebServer();

  // Binds options.listen and serves on a thread of its own; returns HOST:PORT with the real
  // port once it accepts. Throws std::invalid_argument naming the address when it cannot bind.
  std::string Start();
  // Stops accepting; returns once the requests in flight have been answered.
  void Stop();

 private:
  using Handler = std::function<HttpReply(const httplib::Request&, const ApiRequest&)>;
  void Route(const std::string& verb, const std::string& pattern, const std::string& name, Handler handler);
  void Answer(const std::string& name, const Handler& handler, const httplib::Request& request,
              httplib::Response& response);

  WebServerOptions options_;
  ApiGateway& gateway_;
  serving::Telemetry& telemetry_;
  std::unique_ptr<httplib::Server> server_;
  std::unique_ptr<serving::HttpListener> listener_;
};

}  // namespace textile::web
