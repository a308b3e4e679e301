#include "indexer/serving/bearer_tokens.h"

#include <fstream>

#include <gtest/gtest.h>

#include "tests/testing/temp_dir.h"

namespace textile::serving {
namespace {

TEST(BearerTokens, TokenFileSkipsCommentsAndBlankLines) {
  testing::TempDir dir("tokens");
  std::ofstream(dir / "t") << "# comment\n\n  first  \r\nsecond\n";
  EXPECT_EQ(ReadTokenFile(dir / "t"), (std::vector<std::string>{"first", "second"}));
}

TEST(BearerTokens, UnusableTokenFilesAreRefusedWithTheCause) {
  testing::TempDir dir("tokens");
  std::ofstream(dir / "empty") << "# only a comment\n\n";
  std::ofstream(dir / "space") << "two words\n";
  auto message = [](const std::filesystem::path& p) {
    try {
      ReadTokenFile(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(dir / "empty"), "token file " + (dir / "empty").string() + " holds no token");
  EXPECT_EQ(message(dir / "space"), "token file " + (dir / "space").string() + ": line 1 holds a space");
  EXPECT_EQ(message(dir / "absent"), "token file " + (dir / "absent").string() + ": cannot be read");
}

TEST(BearerTokens, OnlyAnAcceptedBearerTokenPasses) {
  BearerTokenProcessor processor({"alpha-1", "beta-22"});
  auto process = [&](std::vector<std::pair<std::string, std::string>> headers,
                     grpc::AuthMetadataProcessor::OutputMetadata* consumed) {
    grpc::AuthMetadataProcessor::InputMetadata input;
    for (const auto& [k, v] : headers) input.emplace(k, v);
    grpc::AuthMetadataProcessor::OutputMetadata response;
    return processor.Process(input, nullptr, consumed, &response);
  };
  // The strings outlive the string_refs of the input map inside process().
  grpc::AuthMetadataProcessor::OutputMetadata consumed;
  EXPECT_EQ(process({}, &consumed).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(process({{"authorization", "Bearer alpha-"}}, &consumed).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(process({{"authorization", "Bearer alpha-12"}}, &consumed).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(process({{"authorization", "alpha-1"}}, &consumed).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(process({{"authorization", "Basic alpha-1"}}, &consumed).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(process({{"x-token", "Bearer alpha-1"}}, &consumed).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(consumed.empty());
  EXPECT_TRUE(process({{"authorization", "Bearer beta-22"}}, &consumed).ok());
  EXPECT_TRUE(process({{"authorization", "Bearer alpha-1"}, {"other", "x"}}, &consumed).ok());
  EXPECT_EQ(processor.accepted(), 2u);
  EXPECT_EQ(processor.refused(), 6u);
  // The accepted token is taken out of what the handlers see.
  EXPECT_EQ(consumed.count("authorization"), 2u);
}

}  // namespace
}  // namespace textile::serving
