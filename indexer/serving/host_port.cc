#include "indexer/serving/host_port.h"

#include <arpa/inet.h>
#include <netinet/in.h>

#include <stdexcept>

#include "indexer/core/parse_number.h"

namespace textile::serving {

std::pair<std::string, int> SplitHostPort(const std::string& address) {
  const auto colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw std::invalid_argument("address '" + address + "' is not HOST:PORT");
  const std::string port = address.substr(colon + 1);
  const std::optional<int> p = ParseInt(port);
  if (!p || *p < 0 || *p > 65535)
    throw std::invalid_argument("address '" + address + "': bad port '" + port + "'");
  return {address.substr(0, colon), *p};
}

bool IsLoopbackHost(const std::string& host) {
  if (host == "localhost") return true;
  std::string name = host;
  if (name.size() > 2 && name.front() == '[' && name.back() == ']') name = name.substr(1, name.size() - 2);
  in_addr v4{};
  if (inet_pton(AF_INET, name.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (inet_pton(AF_INET6, name.c_str(), &v6) == 1) {
    if (IN6_IS_ADDR_LOOPBACK(&v6)) return true;
    return IN6_IS_ADDR_V4MAPPED(&v6) && v6.s6_addr[12] == 127;
  }
  return false;
}

}  // namespace textile::serving
