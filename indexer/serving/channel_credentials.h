#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <grpcpp/grpcpp.h>

namespace textile::serving {

// A client's side of "Who may call" (docs/operations.md), the match of ServerSecurityOptions:
//   --tls                            TLS, the server's certificate checked against the system's CAs
//   --tls-ca FILE                    TLS, the server's certificate checked against these PEM CAs
//   --tls-cert FILE --tls-key FILE   mutual TLS: this client certificate and key (implies TLS)
//   --tls-server-name NAME           the name the server's certificate must carry, when the
//                                    address does not (an IP list for round_robin, a tunnel)
//   --token-file FILE                send the file's first token as 'authorization: Bearer TOKEN'
//                                    (gRPC's AccessTokenCredentials; TLS only)
struct ClientSecurityOptions {
  bool tls = false;
  std::string tls_ca, tls_cert, tls_key, tls_server_name, token_file;
  bool UsesTls() const { return tls || !tls_ca.empty() || !tls_cert.empty() || !tls_server_name.empty(); }
};

// Binds the flags above to *options (one registration for every client).
void AddClientSecurityFlags(CLI::App& app, ClientSecurityOptions* options);

// The channel credentials the options ask for (insecure without TLS). Throws std::invalid_argument
// naming the flag: an unreadable file, a certificate without its key, a token without TLS.
std::shared_ptr<grpc::ChannelCredentials> MakeChannelCredentials(const ClientSecurityOptions& options);

// A channel to `target` with those credentials and `args` (plus the server-name override).
std::shared_ptr<grpc::Channel> CreateChannel(const std::string& target, const ClientSecurityOptions& options,
                                             grpc::ChannelArguments args = {});

}  // namespace textile::serving
