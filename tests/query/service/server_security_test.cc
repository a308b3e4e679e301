// Who may call textile-query-server (docs/operations.md) and its server-side call cap: the
// server's binary on loopback port 0 with certificates the test makes (openssl); refused calls
// never reach the service (its own search counter, read with Stats, stays where it was).
#include <fstream>

#include <gtest/gtest.h>

#include "indexer/serving/channel_credentials.h"
#include "query/service/query_client.h"
#include "tests/testing/query_test_util.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/server_process.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/tls_certificates.h"

namespace textile::query {
namespace {

using textile::testing::ServerProcess;
using textile::testing::TempDir;

class QueryServerSecurity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("query_security");
    certs_ = new textile::testing::TlsCertificates(textile::testing::MakeTlsCertificates(*dir_ / "certs"));
    testing::WriteStore(*dir_ / "store", textile::testing::ProceduralFeatureCatalogue(4, {0, 40}));
    std::ofstream(*dir_ / "tokens") << "query-token-42\n";
    std::ofstream(*dir_ / "wrong_token") << "query-token-43\n";
  }
  static void TearDownTestSuite() {
    delete certs_;
    delete dir_;
  }
  static std::vector<std::string> Argv(const std::vector<std::string>& flags) {
    std::vector<std::string> argv = {testing::Bin("textile-query-server"), "--db", (*dir_ / "store").string(),
                                     "--listen", "127.0.0.1:0", "--threads", "1"};
    argv.insert(argv.end(), flags.begin(), flags.end());
    return argv;
  }
  serving::ClientSecurityOptions Client(const std::string& token_file) const {
    serving::ClientSecurityOptions o;
    o.tls_ca = certs_->ca.string();
    o.token_file = token_file;
    return o;
  }
  static grpc::Status Search(const std::string& address, const serving::ClientSecurityOptions& client) {
    auto stub = v1::QueryService::NewStub(MakeChannel(address, client));
    v1::SearchRequest request;
    request.set_sample_id("t001_r0");
    request.set_k(3);
    v1::SearchResponse response;
    return testing::Call(*stub, request, &response, 30);
  }
  static TempDir* dir_;
  static textile::testing::TlsCertificates* certs_;
};
TempDir* QueryServerSecurity::dir_ = nullptr;
textile::testing::TlsCertificates* QueryServerSecurity::certs_ = nullptr;

TEST_F(QueryServerSecurity, TlsAndTokensRefuseBeforeAnySearch) {
  ServerProcess server(Argv({"--tls-cert", certs_->server_cert.string(), "--tls-key", certs_->server_key.string(),
                             "--token-file", (*dir_ / "tokens").string()}));
  const std::string right = (*dir_ / "tokens").string();
  EXPECT_EQ(Search(server.address(), {}).error_code(), grpc::StatusCode::UNAVAILABLE) << "plaintext against TLS";
  serving::ClientSecurityOptions wrong_ca = Client(right);
  wrong_ca.tls_ca = certs_->other_ca.string();
  EXPECT_EQ(Search(server.address(), wrong_ca).error_code(), grpc::StatusCode::UNAVAILABLE) << "wrong CA";
  EXPECT_EQ(Search(server.address(), Client("")).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Search(server.address(), Client((*dir_ / "wrong_token").string())).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);

  // None of them reached the service: its counter of searches is still 0.
  auto stub = v1::QueryService::NewStub(MakeChannel(server.address(), Client(right)));
  auto searches = [&] {
    grpc::ClientContext context;
    v1::StatsResponse stats;
    EXPECT_TRUE(stub->Stats(&context, v1::StatsRequest(), &stats).ok());
    return stats.searches();
  };
  EXPECT_EQ(searches(), 0);
  const grpc::Status ok = Search(server.address(), Client(right));
  EXPECT_TRUE(ok.ok()) << ok.error_message();
  EXPECT_EQ(searches(), 1);

  // The command-line client takes the same options.
  const auto cli = [&](const std::string& token) {
    std::vector<std::string> argv = {testing::Bin("textile-query"), "--server", server.address(), "--id", "t002_r0",
                                     "--k", "2", "--json", "--tls-ca", certs_->ca.string()};
    if (!token.empty()) argv.insert(argv.end(), {"--token-file", token});
    return textile::testing::RunCommand(argv, {.timeout_s = 60});
  };
  const auto accepted = cli(right);
  EXPECT_TRUE(textile::testing::ExitedWith(accepted, 0));
  EXPECT_NE(accepted.out.find("\"query\":\"t002_r0\""), std::string::npos) << accepted.out;
  const auto refused = cli("");
  EXPECT_TRUE(textile::testing::ExitedWith(refused, 1));
  EXPECT_NE(refused.err.find("no bearer token"), std::string::npos) << refused.err;
  EXPECT_EQ(searches(), 2);

  EXPECT_EQ(server.Terminate(), 0) << server.Stderr();
  EXPECT_NE(server.Stderr().find("textile-query-server: TLS, bearer tokens (1 accepted)"), std::string::npos)
      << server.Stderr();
  EXPECT_NE(server.Stderr().find("refused (UNAUTHENTICATED)"), std::string::npos) << server.Stderr();
}

TEST_F(QueryServerSecurity, MutualTlsNeedsAClientCertificateOfItsCa) {
  ServerProcess server(Argv({"--tls-cert", certs_->server_cert.string(), "--tls-key", certs_->server_key.string(),
                             "--tls-client-ca", certs_->ca.string()}));
  serving::ClientSecurityOptions client = Client("");
  EXPECT_EQ(Search(server.address(), client).error_code(), grpc::StatusCode::UNAVAILABLE) << "no certificate";
  client.tls_cert = certs_->other_client_cert.string();
  client.tls_key = certs_->other_client_key.string();
  EXPECT_EQ(Search(server.address(), client).error_code(), grpc::StatusCode::UNAVAILABLE) << "another CA's";
  client.tls_cert = certs_->client_cert.string();
  client.tls_key = certs_->client_key.string();
  const grpc::Status ok = Search(server.address(), client);
  EXPECT_TRUE(ok.ok()) << ok.error_message();
  EXPECT_EQ(server.Terminate(), 0);
}

TEST_F(QueryServerSecurity, PlaintextOnANetworkAddressNeedsInsecure) {
  // Refused at once, before the catalogue is loaded.
  const auto refused = textile::testing::RunCommand(
      {testing::Bin("textile-query-server"), "--db", (*dir_ / "store").string(), "--listen", "0.0.0.0:0"},
      {.timeout_s = 60});
  EXPECT_TRUE(textile::testing::ExitedWith(refused, 2));
  EXPECT_NE(refused.err.find("textile-query-server: refusing plaintext on '0.0.0.0'"), std::string::npos)
      << refused.err;
  EXPECT_EQ(refused.err.find("loaded"), std::string::npos) << refused.err;
  std::vector<std::string> argv = Argv({"--insecure"});
  argv[4] = "0.0.0.0:0";
  ServerProcess insecure(argv);
  EXPECT_EQ(insecure.address().rfind("0.0.0.0:", 0), 0u);
  EXPECT_EQ(insecure.Terminate(), 0);
}

// A client that sends no deadline gets the server's --max-call-seconds.
TEST_F(QueryServerSecurity, TheServerCapsASearchWithoutADeadline) {
  ServerProcess server(Argv({"--max-call-seconds", "0.000001"}));
  auto stub = testing::Stub(server.address());
  v1::SearchRequest request;
  request.set_sample_id("t001_r0");
  request.set_mode(v1::BRUTE_FORCE);
  v1::SearchResponse response;
  grpc::ClientContext context;  // no deadline
  EXPECT_EQ(stub->Search(&context, request, &response).error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_EQ(server.Terminate(), 0);
}

// One search at a time and one waiting (--threads 1 --max-queue 1): a burst gets RESOURCE_EXHAUSTED
// for what does not fit instead of a growing queue, and the server goes on serving.
TEST_F(QueryServerSecurity, ABoundedQueueRefusesTheOverflow) {
  ServerProcess server(Argv({"--max-queue", "1"}));
  auto stub = testing::Stub(server.address());
  auto calls = testing::StartBruteForceSearches(*stub, "t000_r0", 32);
  int ok = 0, refused = 0;
  for (auto& call : calls) {
    const grpc::Status s = call.get();
    ok += s.ok();
    if (s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      ++refused;
      EXPECT_EQ(s.error_message(), "server busy: 1 searches already queued");
    }
  }
  EXPECT_GE(ok, 1);
  EXPECT_GE(refused, 1);
  EXPECT_EQ(ok + refused, 32);
  v1::SearchRequest request;
  request.set_sample_id("t000_r0");
  v1::SearchResponse response;
  EXPECT_TRUE(testing::Call(*stub, request, &response).ok());
  EXPECT_EQ(server.Terminate(), 0);
}

}  // namespace
}  // namespace textile::query
