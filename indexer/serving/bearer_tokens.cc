#include "indexer/serving/bearer_tokens.h"

#include <fstream>
#include <stdexcept>

#include <openssl/crypto.h>

namespace textile::serving {
namespace {

constexpr std::string_view kBearer = "Bearer ";

std::string_view Trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

}  // namespace

std::vector<std::string> ReadTokenFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("token file " + path.string() + ": cannot be read");
  std::vector<std::string> tokens;
  for (std::string line; std::getline(in, line);) {
    const std::string_view token = Trim(line);
    if (token.empty() || token.front() == '#') continue;
    if (token.find_first_of(" \t") != std::string_view::npos)
      throw std::invalid_argument("token file " + path.string() + ": line " +
                                  std::to_string(tokens.size() + 1) + " holds a space");
    tokens.emplace_back(token);
  }
  if (tokens.empty()) throw std::invalid_argument("token file " + path.string() + " holds no token");
  return tokens;
}

BearerTokenProcessor::BearerTokenProcessor(std::vector<std::string> tokens) : tokens_(std::move(tokens)) {}

// Every accepted token is compared in full (CRYPTO_memcmp: time independent of where the bytes
// differ), so the answer's timing does not tell a caller how much of a guess was right.
bool BearerTokenProcessor::Accepts(std::string_view token) const {
  bool match = false;
  for (const std::string& t : tokens_)
    match |= t.size() == token.size() && CRYPTO_memcmp(t.data(), token.data(), t.size()) == 0;
  return match;
}

grpc::Status BearerTokenProcessor::Process(const InputMetadata& auth_metadata, grpc::AuthContext*,
                                           OutputMetadata* consumed_auth_metadata, OutputMetadata*) {
  const auto header = auth_metadata.find("authorization");
  if (header == auth_metadata.end()) {
    ++refused_;
    return {grpc::StatusCode::UNAUTHENTICATED,
            "no bearer token: this server needs 'authorization: Bearer TOKEN' (--token-file)"};
  }
  const std::string_view value(header->second.data(), header->second.size());
  if (value.substr(0, kBearer.size()) != kBearer || !Accepts(value.substr(kBearer.size()))) {
    ++refused_;
    return {grpc::StatusCode::UNAUTHENTICATED, "bearer token not accepted"};
  }
  consumed_auth_metadata->emplace(std::string(header->first.data(), header->first.size()),
                                  std::string(value));
  ++accepted_;
  return grpc::Status::OK;
}

}  // namespace textile::serving
