#include "indexer/serving/http_listener.h"

#include <sys/socket.h>

#include <chrono>
#include <stdexcept>

#include <httplib.h>

#include "indexer/serving/host_port.h"

namespace textile::serving {

HttpListener::~HttpListener() { Stop(); }

std::string HttpListener::Start(const std::string& listen, const std::string& flag) {
  const auto [host, port] = SplitHostPort(listen);
  const std::string bind_host =
      host.size() > 1 && host.front() == '[' ? host.substr(1, host.size() - 2) : host;
  server_.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  const int bound = port == 0 ? server_.bind_to_any_port(bind_host)
                              : (server_.bind_to_port(bind_host, port) ? port : -1);
  if (bound <= 0) throw std::invalid_argument(flag + ": cannot listen on " + listen);
  thread_ = std::thread([this] { server_.listen_after_bind(); });
  // Stop before the loop runs would be lost (cpp-httplib's stop() acts on a running server).
  while (!server_.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return host + ":" + std::to_string(bound);
}

void HttpListener::Stop() {
  if (!thread_.joinable()) return;
  server_.stop();
  thread_.join();
}

}  // namespace textile::serving
