#pragma once

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include <grpcpp/security/auth_metadata_processor.h>

namespace textile::serving {

// The tokens of a --token-file: one per line, surrounding whitespace trimmed, blank lines and
// lines starting with '#' skipped (several lines let a token be rotated: the new one is added,
// clients move over, the old one is removed). Throws std::invalid_argument naming the file when it
// cannot be read or holds no token.
std::vector<std::string> ReadTokenFile(const std::filesystem::path& path);

// The server's bearer-token check (RFC 6750 "authorization: Bearer TOKEN", what
// grpc::AccessTokenCredentials sends). gRPC runs it on each call's metadata before the call
// reaches a service, so a call without an accepted token ends with UNAUTHENTICATED and no handler
// sees it. The accepted token is removed from the metadata the handlers see.
class BearerTokenProcessor final : public grpc::AuthMetadataProcessor {
 public:
  explicit BearerTokenProcessor(std::vector<std::string> tokens);

  // A comparison of a few strings: run inline, not on gRPC's thread pool.
  bool IsBlocking() const override { return false; }
  grpc::Status Process(const InputMetadata& auth_metadata, grpc::AuthContext* context,
                       OutputMetadata* consumed_auth_metadata,
                       OutputMetadata* response_metadata) override;

  size_t tokens() const { return tokens_.size(); }
  size_t accepted() const { return accepted_; }
  size_t refused() const { return refused_; }

 private:
  bool Accepts(std::string_view token) const;
  std::vector<std::string> tokens_;
  std::atomic<size_t> accepted_{0}, refused_{0};
};

}  // namespace textile::serving
