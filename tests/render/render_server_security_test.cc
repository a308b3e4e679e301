// Who may call textile-render-server (docs/operations.md): the server's binary started for
// real on loopback port 0 with certificates the test makes (openssl), called over TLS, mutual TLS
// and with bearer tokens through textile::serving's client channel; refused calls must do no work
// (the server's own counters, printed when it stops, show none of them).
#include <csignal>
#include <fstream>

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "indexer/serving/channel_credentials.h"
#include "indexer/store/feature_store.h"
#include "proto/textile/v1/render.grpc.pb.h"
#include "tests/testing/child_process.h"
#include "tests/testing/command_runner.h"
#include "tests/testing/render_maps.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/tls_certificates.h"

namespace textile::render {
namespace {

namespace fs = std::filesystem;
using std::chrono_literals::operator""ms;
constexpr char kServer[] = TEXTILE_BINARY_DIR "/bin/textile-render-server";

class RenderServerSecurity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir("render_security");
    certs_ = new testing::TlsCertificates(testing::MakeTlsCertificates(*dir_ / "certs"));
    auto store = store::FeatureStore::Open(*dir_ / "store");
    testing::CommitSurface(*store, testing::ProceduralSurface(31, 32, 3, "a"));
    std::ofstream(*dir_ / "tokens") << "# rotated monthly\nold-token-1234\n\n  right-token-5678  \n";
    std::ofstream(*dir_ / "right_token") << "right-token-5678\n";
    std::ofstream(*dir_ / "wrong_token") << "right-token-567\n";
  }
  static void TearDownTestSuite() {
    delete certs_;
    delete dir_;
  }

  // Starts the server with these flags; returns its address from the `listening on` line.
  std::string Start(const std::vector<std::string>& flags) {
    std::vector<std::string> argv = {kServer, "--db", (*dir_ / "store").string(), "--listen", "127.0.0.1:0"};
    argv.insert(argv.end(), flags.begin(), flags.end());
    server_ = std::make_unique<testing::ChildProcess>(argv);
    const std::string line = server_->ReadLine(60000ms);
    EXPECT_EQ(line.rfind("listening on 127.0.0.1:", 0), 0u) << line;
    return line.substr(std::string("listening on ").size());
  }

  // One small render through a channel with these client options.
  grpc::Status Render(const std::string& address, const serving::ClientSecurityOptions& client) {
    auto stub = v1::RenderService::NewStub(serving::CreateChannel(address, client));
    v1::RenderRequest request;
    request.set_sample_id("a");
    request.set_geometry("plane");
    request.set_width(32);
    request.set_height(32);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    v1::RenderResponse response;
    const grpc::Status status = stub->Render(&context, request, &response);
    if (status.ok()) {
      EXPECT_GT(response.png().size(), 100u);
    }
    return status;
  }

  // SIGTERM, exit 0; the server's stderr (its counters).
  std::string Stop() {
    server_->Signal(SIGTERM);
    EXPECT_EQ(server_->Wait(), 0) << server_->Stderr();
    return server_->Stderr();
  }

  serving::ClientSecurityOptions Tls() const {
    serving::ClientSecurityOptions o;
    o.tls_ca = certs_->ca.string();
    return o;
  }

  static testing::TempDir* dir_;
  static testing::TlsCertificates* certs_;
  std::unique_ptr<testing::ChildProcess> server_;
};
testing::TempDir* RenderServerSecurity::dir_ = nullptr;
testing::TlsCertificates* RenderServerSecurity::certs_ = nullptr;

TEST_F(RenderServerSecurity, TlsServesAClientThatTrustsItsCaAndNoOtherClient) {
  const std::string address =
      Start({"--tls-cert", certs_->server_cert.string(), "--tls-key", certs_->server_key.string()});
  EXPECT_EQ(Render(address, {}).error_code(), grpc::StatusCode::UNAVAILABLE) << "plaintext against TLS";
  serving::ClientSecurityOptions wrong_ca = Tls();
  wrong_ca.tls_ca = certs_->other_ca.string();
  EXPECT_EQ(Render(address, wrong_ca).error_code(), grpc::StatusCode::UNAVAILABLE) << "a CA that did not issue it";
  serving::ClientSecurityOptions wrong_name = Tls();
  wrong_name.tls_server_name = "elsewhere.example";
  EXPECT_EQ(Render(address, wrong_name).error_code(), grpc::StatusCode::UNAVAILABLE) << "a name it does not carry";
  const grpc::Status right = Render(address, Tls());
  EXPECT_TRUE(right.ok()) << right.error_message();
  const std::string log = Stop();
  EXPECT_NE(log.find("textile-render-server: TLS\n"), std::string::npos) << log;
  EXPECT_NE(log.find("stopped; 1 renders, 0 abandoned, 0 refused; cache 0 hits, 1 misses"), std::string::npos) << log;
}

TEST_F(RenderServerSecurity, MutualTlsAndTokensRefuseBeforeAnyWork) {
  const std::string address =
      Start({"--tls-cert", certs_->server_cert.string(), "--tls-key", certs_->server_key.string(),
             "--tls-client-ca", certs_->ca.string(), "--token-file", (*dir_ / "tokens").string()});
  serving::ClientSecurityOptions client = Tls();
  client.token_file = (*dir_ / "right_token").string();
  EXPECT_EQ(Render(address, client).error_code(), grpc::StatusCode::UNAVAILABLE) << "no client certificate";
  client.tls_cert = certs_->other_client_cert.string();
  client.tls_key = certs_->other_client_key.string();
  EXPECT_EQ(Render(address, client).error_code(), grpc::StatusCode::UNAVAILABLE) << "a certificate of another CA";

  client.tls_cert = certs_->client_cert.string();
  client.tls_key = certs_->client_key.string();
  client.token_file.clear();
  const grpc::Status missing = Render(address, client);
  EXPECT_EQ(missing.error_code(), grpc::StatusCode::UNAUTHENTICATED) << missing.error_message();
  EXPECT_NE(missing.error_message().find("no bearer token"), std::string::npos) << missing.error_message();
  client.token_file = (*dir_ / "wrong_token").string();  // the right one less its last character
  const grpc::Status wrong = Render(address, client);
  EXPECT_EQ(wrong.error_code(), grpc::StatusCode::UNAUTHENTICATED) << wrong.error_message();
  EXPECT_EQ(wrong.error_message(), "bearer token not accepted");

  client.token_file = (*dir_ / "right_token").string();
  const grpc::Status right = Render(address, client);
  EXPECT_TRUE(right.ok()) << right.error_message();
  const std::string log = Stop();
  EXPECT_NE(log.find("TLS, client certificates required, bearer tokens (2 accepted)"), std::string::npos) << log;
  EXPECT_NE(log.find("1 calls with an accepted token, 2 refused (UNAUTHENTICATED)"), std::string::npos) << log;
  // Only the accepted call reached the renderer and its cache.
  EXPECT_NE(log.find("stopped; 1 renders, 0 abandoned, 0 refused; cache 0 hits, 1 misses"), std::string::npos) << log;
}

TEST_F(RenderServerSecurity, PlaintextOnANetworkAddressNeedsInsecure) {
  const std::vector<std::string> base = {kServer, "--db", (*dir_ / "store").string(), "--listen", "0.0.0.0:0"};
  const testing::CommandResult refused = testing::RunCommand(base, {.timeout_s = 60});
  EXPECT_TRUE(testing::ExitedWith(refused, 2));
  EXPECT_NE(refused.err.find("refusing plaintext on '0.0.0.0', which other machines can reach: give --tls-cert "
                             "and --tls-key, or --insecure"),
            std::string::npos)
      << refused.err;
  EXPECT_EQ(refused.out, "");

  std::vector<std::string> argv = base;
  argv.push_back("--insecure");
  testing::ChildProcess insecure(argv);
  EXPECT_EQ(insecure.ReadLine(60000ms).rfind("listening on 0.0.0.0:", 0), 0u);
  insecure.Signal(SIGTERM);
  EXPECT_EQ(insecure.Wait(), 0);
  EXPECT_NE(insecure.Stderr().find("plaintext (--insecure)"), std::string::npos) << insecure.Stderr();
}

TEST_F(RenderServerSecurity, BadSecurityFlagsAreRefusedWithTheCause) {
  const std::vector<std::string> base = {kServer, "--db", (*dir_ / "store").string(), "--listen", "127.0.0.1:0"};
  struct Case {
    std::vector<std::string> flags;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--tls-cert", certs_->server_cert.string(), "--tls-key", certs_->client_key.string()},
       "is not the key of the certificate in --tls-cert"},
      {{"--tls-cert", certs_->server_key.string(), "--tls-key", certs_->server_key.string()},
       "no PEM certificate in it"},
      {{"--tls-cert", certs_->server_cert.string(), "--tls-key", certs_->server_key.string(), "--token-file",
        (*dir_ / "none").string()},
       "token file " + (*dir_ / "none").string() + ": cannot be read"},
      {{"--tls-cert", certs_->server_cert.string()}, "--tls-cert requires --tls-key"},
      {{"--token-file", (*dir_ / "tokens").string()}, "--token-file requires --tls-cert"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    std::vector<std::string> argv = base;
    argv.insert(argv.end(), c.flags.begin(), c.flags.end());
    const testing::CommandResult r = testing::RunCommand(argv, {.timeout_s = 60});
    EXPECT_TRUE(testing::ExitedWithFailure(r));
    EXPECT_NE((r.out + r.err).find(c.message), std::string::npos) << r.out << r.err;
    EXPECT_EQ(r.out.find("listening on"), std::string::npos);
  }
}

}  // namespace
}  // namespace textile::render
