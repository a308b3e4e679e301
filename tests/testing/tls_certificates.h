#pragma once

#include <filesystem>

namespace textile::testing {

// PEM certificates and keys for the TLS tests, made by the openssl CLI in `dir` (EC P-256, valid
// two days): a CA, a server certificate it issued for 127.0.0.1 and localhost, a client
// certificate it issued, and a second, unrelated CA with a client certificate of its own (the
// "wrong CA"). Throws std::runtime_error with openssl's output when a step fails.
struct TlsCertificates {
  std::filesystem::path ca, server_cert, server_key, client_cert, client_key;
  std::filesystem::path other_ca, other_client_cert, other_client_key;
};
TlsCertificates MakeTlsCertificates(const std::filesystem::path& dir);

}  // namespace textile::testing
