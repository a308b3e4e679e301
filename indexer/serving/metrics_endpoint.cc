#include "indexer/serving/metrics_endpoint.h"

#include <httplib.h>

#include "indexer/serving/http_listener.h"

namespace textile::serving {

MetricsEndpoint::MetricsEndpoint(const std::string& listen, std::function<std::string()> exposition)
    : server_(std::make_unique<httplib::Server>()), listener_(std::make_unique<HttpListener>(*server_)) {
  server_->Get("/metrics", [exposition](const httplib::Request&, httplib::Response& response) {
    response.set_content(exposition(), "text/plain; version=0.0.4; charset=utf-8");
  });
  address_ = listener_->Start(listen, "--metrics-listen");
}

MetricsEndpoint::~MetricsEndpoint() { listener_->Stop(); }

}  // namespace textile::serving
