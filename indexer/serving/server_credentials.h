#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <grpcpp/security/server_credentials.h>

#include "indexer/serving/bearer_tokens.h"

namespace textile::serving {

// Who may call a server (docs/operations.md, "Who may call"):
//   --tls-cert FILE --tls-key FILE   TLS with this PEM certificate chain and key (gRPC's
//                                    SslServerCredentials)
//   --tls-client-ca FILE             mutual TLS: a client must present a certificate issued by
//                                    one of these CAs, or its handshake fails
//   --token-file FILE                bearer tokens (ReadTokenFile); needs TLS, since gRPC sends
//                                    call credentials only over a secure channel
//   --insecure                       allows plaintext on an address other than loopback
// Plain loopback without any of them stays the default for local use.
// The flags' group in --help.
inline constexpr char kFlagGroup[] = "Who may call (docs/operations.md)";

struct ServerSecurityOptions {
  std::string tls_cert, tls_key, tls_client_ca, token_file;
  bool insecure = false;
};

// Binds the flags above to *options (one registration for every server).
void AddServerSecurityFlags(CLI::App& app, ServerSecurityOptions* options);

struct ServerSecurity {
  std::shared_ptr<grpc::ServerCredentials> credentials;
  std::shared_ptr<BearerTokenProcessor> tokens;  // null without --token-file
  std::string description;                       // "TLS, client certificates required, ..."
};

// The credentials for serving on `listen_host`. Throws std::invalid_argument with the cause: a
// certificate without its key (or the other way round), a file that cannot be read or is not PEM,
// a key that does not belong to the certificate, a client CA or token file without TLS, or
// plaintext on an address reachable from the network without `insecure`.
ServerSecurity MakeServerSecurity(const ServerSecurityOptions& options, const std::string& listen_host);

// --tls-cert FILE and --tls-key FILE (each needing the other) in the "Who may call" group;
// `whose` names the certificate in the help ("serve TLS with", "mutual TLS: the client's").
void AddKeyPairFlags(CLI::App& app, std::string* cert, std::string* key, const std::string& whose);

// The text of a PEM file given with `flag`; throws std::invalid_argument naming both when it
// cannot be read (the client's files too).
std::string ReadPemFile(const std::string& path, const std::string& flag);

}  // namespace textile::serving
