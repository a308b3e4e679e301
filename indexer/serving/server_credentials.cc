#include "indexer/serving/server_credentials.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include "indexer/serving/host_port.h"

namespace textile::serving {

std::string ReadPemFile(const std::string& path, const std::string& flag) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(flag + " " + path + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

namespace {

using Bio = std::unique_ptr<BIO, decltype(&BIO_free)>;
Bio MemoryBio(const std::string& pem) { return Bio(BIO_new_mem_buf(pem.data(), int(pem.size())), BIO_free); }

// The first certificate of a PEM text; throws naming the flag and file when there is none.
std::unique_ptr<X509, decltype(&X509_free)> FirstCertificate(const std::string& pem, const std::string& what) {
  Bio bio = MemoryBio(pem);
  std::unique_ptr<X509, decltype(&X509_free)> cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr),
                                                   X509_free);
  if (!cert) throw std::invalid_argument(what + ": no PEM certificate in it");
  return cert;
}

// gRPC only logs a bad certificate or key pair and then fails to start: check them here, so the
// program can say which file is wrong.
void CheckKeyPair(const std::string& cert_pem, const std::string& key_pem, const ServerSecurityOptions& o) {
  auto cert = FirstCertificate(cert_pem, "--tls-cert " + o.tls_cert);
  Bio bio = MemoryBio(key_pem);
  std::unique_ptr<EVP_PKEY, decltype(&EVP_PKEY_free)> key(
      PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr), EVP_PKEY_free);
  if (!key) throw std::invalid_argument("--tls-key " + o.tls_key + ": no PEM private key in it");
  if (X509_check_private_key(cert.get(), key.get()) != 1)
    throw std::invalid_argument("--tls-key " + o.tls_key + " is not the key of the certificate in --tls-cert " +
                                o.tls_cert);
}

}  // namespace

void AddKeyPairFlags(CLI::App& app, std::string* cert, std::string* key, const std::string& whose) {
  auto* cert_option = app.add_option("--tls-cert", *cert, whose + " PEM certificate (chain)")->group(kFlagGroup);
  auto* key_option = app.add_option("--tls-key", *key, "the PEM private key of --tls-cert")->group(kFlagGroup);
  cert_option->needs(key_option);
  key_option->needs(cert_option);
}

void AddServerSecurityFlags(CLI::App& app, ServerSecurityOptions* options) {
  const std::string group = kFlagGroup;
  AddKeyPairFlags(app, &options->tls_cert, &options->tls_key, "serve TLS with this");
  auto* cert = app.get_option("--tls-cert");
  app.add_option("--tls-client-ca", options->tls_client_ca,
                 "mutual TLS: require client certificates issued by these PEM CA certificates")
      ->needs(cert)
      ->group(group);
  app.add_option("--token-file", options->token_file,
                 "accept calls carrying 'authorization: Bearer TOKEN' for a TOKEN of this file "
                 "(one per line; needs TLS)")
      ->needs(cert)
      ->group(group);
  app.add_flag("--insecure", options->insecure,
               "allow plaintext (no TLS) on an address other than loopback")
      ->group(group);
}

ServerSecurity MakeServerSecurity(const ServerSecurityOptions& options, const std::string& listen_host) {
  const bool tls = !options.tls_cert.empty() || !options.tls_key.empty();
  ServerSecurity security;
  if (!tls) {
    if (!options.tls_client_ca.empty())
      throw std::invalid_argument("--tls-client-ca needs --tls-cert and --tls-key");
    if (!options.token_file.empty())
      throw std::invalid_argument("--token-file needs --tls-cert and --tls-key: gRPC clients send bearer "
                                  "tokens only over TLS");
    if (!options.insecure && !IsLoopbackHost(listen_host))
      throw std::invalid_argument("refusing plaintext on '" + listen_host +
                                  "', which other machines can reach: give --tls-cert and --tls-key, "
                                  "or --insecure to serve without TLS anyway");
    security.credentials = grpc::InsecureServerCredentials();
    security.description = IsLoopbackHost(listen_host) ? "plaintext (loopback)" : "plaintext (--insecure)";
    return security;
  }
  if (options.tls_cert.empty() || options.tls_key.empty())
    throw std::invalid_argument("--tls-cert and --tls-key go together");
  grpc::SslServerCredentialsOptions ssl;
  grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
  pair.cert_chain = ReadPemFile(options.tls_cert, "--tls-cert");
  pair.private_key = ReadPemFile(options.tls_key, "--tls-key");
  CheckKeyPair(pair.cert_chain, pair.private_key, options);
  ssl.pem_key_cert_pairs.push_back(pair);
  security.description = "TLS";
  if (!options.tls_client_ca.empty()) {
    ssl.pem_root_certs = ReadPemFile(options.tls_client_ca, "--tls-client-ca");
    FirstCertificate(ssl.pem_root_certs, "--tls-client-ca " + options.tls_client_ca);
    ssl.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
    security.description += ", client certificates required";
  } else {
    ssl.client_certificate_request = GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE;
  }
  security.credentials = grpc::SslServerCredentials(ssl);
  if (!options.token_file.empty()) {
    security.tokens = std::make_shared<BearerTokenProcessor>(ReadTokenFile(options.token_file));
    security.credentials->SetAuthMetadataProcessor(security.tokens);
    security.description += ", bearer tokens (" + std::to_string(security.tokens->tokens()) + " accepted)";
  }
  return security;
}

}  // namespace textile::serving
