#pragma once

#include <functional>
#include <memory>
#include <string>

namespace httplib {
class Server;
}

namespace textile::serving {

class HttpListener;

// A small HTTP server (cpp-httplib) answering GET /metrics with exposition() as
// "text/plain; version=0.0.4" (the Prometheus text format), on its own thread.
class MetricsEndpoint {
 public:
  // Binds `listen` (HOST:PORT, port 0: a free one); throws std::invalid_argument naming the
  // address when it cannot.
  MetricsEndpoint(const std::string& listen, std::function<std::string()> exposition);
  ~MetricsEndpoint();  // stops serving
  const std::string& address() const { return address_; }  // HOST:PORT with the real port

 private:
  std::unique_ptr<httplib::Server> server_;
  std::unique_ptr<HttpListener> listener_;
  std::string address_;
};

}  // namespace textile::serving
