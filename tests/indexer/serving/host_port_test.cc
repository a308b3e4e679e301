#include "indexer/serving/host_port.h"

#include <gtest/gtest.h>

namespace textile::serving {
namespace {

TEST(HostPort, SplitsHostAndPort) {
  EXPECT_EQ(SplitHostPort("127.0.0.1:0"), std::make_pair(std::string("127.0.0.1"), 0));
  EXPECT_EQ(SplitHostPort("[::1]:50051"), std::make_pair(std::string("[::1]"), 50051));
  EXPECT_THROW(SplitHostPort("localhost"), std::invalid_argument);
  EXPECT_THROW(SplitHostPort("localhost:http"), std::invalid_argument);
  EXPECT_THROW(SplitHostPort("localhost:70000"), std::invalid_argument);
  EXPECT_THROW(SplitHostPort(":80"), std::invalid_argument);
}

TEST(HostPort, OnlyLoopbackAddressesCountAsLoopback) {
  for (const char* host : {"localhost", "127.0.0.1", "127.1.2.3", "::1", "[::1]", "::ffff:127.0.0.1"})
    EXPECT_TRUE(IsLoopbackHost(host)) << host;
  for (const char* host : {"", "0.0.0.0", "[::]", "::", "10.0.0.1", "128.0.0.1", "::ffff:10.0.0.1",
                           "example.org", "localhost.example.org", "127.0.0.1.nip.io"})
    EXPECT_FALSE(IsLoopbackHost(host)) << host;
}

}  // namespace
}  // namespace textile::serving
