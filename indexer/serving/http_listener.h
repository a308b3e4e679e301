#pragma once

#include <memory>
#include <string>
#include <thread>

namespace httplib {
class Server;
}

namespace textile::serving {

// Runs a cpp-httplib server on its own thread. The address is bound without SO_REUSEPORT
// (cpp-httplib's default sets it, and a second server on a port in use would then share it
// instead of failing).
class HttpListener {
 public:
  explicit HttpListener(httplib::Server& server) : server_(server) {}
  ~HttpListener();  // Stop

  // Binds `listen` (HOST:PORT, port 0: a free one; HOST may be a bracketed IPv6 address) and
  // returns once the server accepts, with HOST:PORT and the real port. Throws
  // std::invalid_argument naming `flag` and the address when it cannot be bound.
  std::string Start(const std::string& listen, const std::string& flag);
  // Stops accepting; returns when the requests in flight have been answered. Idempotent.
  void Stop();

 private:
  httplib::Server& server_;
  std::thread thread_;
};

}  // namespace textile::serving
