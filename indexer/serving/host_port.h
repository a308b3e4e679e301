#pragma once

#include <string>
#include <utility>

namespace textile::serving {

// "HOST:PORT" -> {HOST, PORT} (HOST may be a bracketed IPv6 address, "[::1]"); throws
// std::invalid_argument naming the address.
std::pair<std::string, int> SplitHostPort(const std::string& address);

// True for the host part of an address that only this machine can reach: "localhost",
// 127.0.0.0/8, ::1 (bracketed or not) and ::ffff:127.x.y.z. Any other name or address, the
// wildcards ("0.0.0.0", "[::]", "") included, counts as reachable from the network.
bool IsLoopbackHost(const std::string& host);

}  // namespace textile::serving
