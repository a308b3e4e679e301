// Server and client credentials from the flags' values: what is refused, and why.
#include <gtest/gtest.h>

#include "indexer/serving/channel_credentials.h"
#include "indexer/serving/server_credentials.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/tls_certificates.h"

namespace textile::serving {
namespace {

std::string Refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(ServerCredentials, PlaintextOnlyOnLoopbackUnlessInsecure) {
  ServerSecurityOptions o;
  EXPECT_EQ(MakeServerSecurity(o, "127.0.0.1").description, "plaintext (loopback)");
  EXPECT_EQ(MakeServerSecurity(o, "[::1]").description, "plaintext (loopback)");
  EXPECT_NE(Refusal([&] { MakeServerSecurity(o, "0.0.0.0"); }).find("refusing plaintext on '0.0.0.0'"),
            std::string::npos);
  EXPECT_NE(Refusal([&] { MakeServerSecurity(o, "10.1.2.3"); }).find("--insecure"), std::string::npos);
  o.insecure = true;
  EXPECT_EQ(MakeServerSecurity(o, "0.0.0.0").description, "plaintext (--insecure)");
}

TEST(ServerCredentials, TokensAndClientCasNeedTls) {
  ServerSecurityOptions o;
  o.token_file = "/nonexistent";
  EXPECT_NE(Refusal([&] { MakeServerSecurity(o, "127.0.0.1"); }).find("--token-file needs --tls-cert"),
            std::string::npos);
  o = {};
  o.tls_client_ca = "/nonexistent";
  EXPECT_NE(Refusal([&] { MakeServerSecurity(o, "127.0.0.1"); }).find("--tls-client-ca needs --tls-cert"),
            std::string::npos);
}

TEST(ServerCredentials, CertificatesAreCheckedBeforeServing) {
  testing::TempDir dir("credentials");
  const testing::TlsCertificates c = testing::MakeTlsCertificates(dir / "certs");
  ServerSecurityOptions o;
  o.tls_cert = c.server_cert.string();
  o.tls_key = c.server_key.string();
  EXPECT_EQ(MakeServerSecurity(o, "0.0.0.0").description, "TLS");
  o.tls_client_ca = c.ca.string();
  EXPECT_EQ(MakeServerSecurity(o, "0.0.0.0").description, "TLS, client certificates required");
  o.tls_client_ca = c.server_key.string();
  EXPECT_EQ(Refusal([&] { MakeServerSecurity(o, "0.0.0.0"); }),
            "--tls-client-ca " + c.server_key.string() + ": no PEM certificate in it");
  o.tls_client_ca.clear();
  o.tls_key = c.other_client_key.string();
  EXPECT_EQ(Refusal([&] { MakeServerSecurity(o, "0.0.0.0"); }),
            "--tls-key " + c.other_client_key.string() + " is not the key of the certificate in --tls-cert " +
                c.server_cert.string());
  o.tls_key = c.server_cert.string();
  EXPECT_EQ(Refusal([&] { MakeServerSecurity(o, "0.0.0.0"); }),
            "--tls-key " + c.server_cert.string() + ": no PEM private key in it");
  o.tls_key = (dir / "absent.key").string();
  EXPECT_EQ(Refusal([&] { MakeServerSecurity(o, "0.0.0.0"); }), "--tls-key " + o.tls_key + ": cannot be read");
}

TEST(ChannelCredentials, TokensNeedTlsAndFilesMustBeReadable) {
  ClientSecurityOptions o;
  EXPECT_FALSE(o.UsesTls());
  o.token_file = "/nonexistent";
  EXPECT_NE(Refusal([&] { MakeChannelCredentials(o); }).find("--token-file needs TLS"), std::string::npos);
  o.tls = true;
  EXPECT_EQ(Refusal([&] { MakeChannelCredentials(o); }), "token file /nonexistent: cannot be read");
  o = {};
  o.tls_ca = "/nonexistent.pem";
  EXPECT_TRUE(o.UsesTls());
  EXPECT_EQ(Refusal([&] { MakeChannelCredentials(o); }), "--tls-ca /nonexistent.pem: cannot be read");
}

}  // namespace
}  // namespace textile::serving
