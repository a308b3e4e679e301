#include "indexer/serving/metrics_endpoint.h"

#include <stdexcept>

#include <httplib.h>

#include "indexer/serving/host_port.h"

namespace textile::serving {

MetricsEndpoint::MetricsEndpoint(const std::string& listen, std::function<std::string()> exposition)
    : server_(std::make_unique<httplib::Server>()) {
  auto [host, port] = SplitHostPort(listen);
  const std::string bind_host =
      host.size() > 1 && host.front() == '[' ? host.substr(1, host.size() - 2) : host;
  server_->Get("/metrics", [exposition](const httplib::Request&, httplib::Response& response) {
    response.set_content(exposition(), "text/plain; version=0.0.4; charset=utf-8");
  });
  const int bound = port == 0 ? server_->bind_to_any_port(bind_host)
                              : (server_->bind_to_port(bind_host, port) ? port : -1);
  if (bound <= 0) throw std::invalid_argument("--metrics-listen: cannot listen on " + listen);
  address_ = host + ":" + std::to_string(bound);
  thread_ = std::thread([this] { server_->listen_after_bind(); });
}

MetricsEndpoint::~MetricsEndpoint() {
  server_->stop();
  if (thread_.joinable()) thread_.join();
}

}  // namespace textile::serving
