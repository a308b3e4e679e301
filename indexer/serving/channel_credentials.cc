#include "indexer/serving/channel_credentials.h"

#include <stdexcept>

#include "indexer/serving/bearer_tokens.h"
#include "indexer/serving/server_credentials.h"

namespace textile::serving {

void AddClientSecurityFlags(CLI::App& app, ClientSecurityOptions* options) {
  const std::string group = kFlagGroup;
  app.add_flag("--tls", options->tls, "TLS, the server's certificate checked against the system's CAs")
      ->group(group);
  app.add_option("--tls-ca", options->tls_ca, "TLS, the server's certificate checked against these PEM CAs")
      ->group(group);
  AddKeyPairFlags(app, &options->tls_cert, &options->tls_key, "mutual TLS: the client's");
  app.add_option("--tls-server-name", options->tls_server_name,
                 "the name the server's certificate must carry, if not the address's host")
      ->group(group);
  app.add_option("--token-file", options->token_file,
                 "send this file's first token as 'authorization: Bearer TOKEN' (needs TLS)")
      ->group(group);
}

std::shared_ptr<grpc::ChannelCredentials> MakeChannelCredentials(const ClientSecurityOptions& options) {
  if (!options.UsesTls()) {
    if (!options.token_file.empty())
      throw std::invalid_argument("--token-file needs TLS (--tls or --tls-ca FILE): gRPC sends bearer tokens "
                                  "only over a secure channel");
    return grpc::InsecureChannelCredentials();
  }
  if (options.tls_cert.empty() != options.tls_key.empty())
    throw std::invalid_argument("--tls-cert and --tls-key go together");
  grpc::SslCredentialsOptions ssl;
  if (!options.tls_ca.empty()) ssl.pem_root_certs = ReadPemFile(options.tls_ca, "--tls-ca");
  if (!options.tls_cert.empty()) {
    ssl.pem_cert_chain = ReadPemFile(options.tls_cert, "--tls-cert");
    ssl.pem_private_key = ReadPemFile(options.tls_key, "--tls-key");
  }
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::SslCredentials(ssl);
  if (!options.token_file.empty())
    credentials = grpc::CompositeChannelCredentials(
        credentials, grpc::AccessTokenCredentials(ReadTokenFile(options.token_file).front()));
  return credentials;
}

std::shared_ptr<grpc::Channel> CreateChannel(const std::string& target, const ClientSecurityOptions& options,
                                             grpc::ChannelArguments args) {
  if (!options.tls_server_name.empty()) args.SetSslTargetNameOverride(options.tls_server_name);
  return grpc::CreateCustomChannel(target, MakeChannelCredentials(options), args);
}

}  // namespace textile::serving
