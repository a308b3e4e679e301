#include "indexer/serving/access_log.h"

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/read_file.h"
#include "tests/testing/temp_dir.h"

namespace textile::serving {
namespace {

RequestRecord Sample() {
  return {"textile.v1.QueryService", "Search", "ipv4:127.0.0.1:5000", "NOT_FOUND", 12.34567, 321, "abc-1"};
}

TEST(AccessLog, LineHasTheDocumentedKeysInOrder) {
  // 2026-01-02T03:04:05.678Z
  const std::string line = AccessLogLine(Sample(), 1767323045678);
  EXPECT_EQ(line,
            R"({"time":"2026-01-02T03:04:05.678Z","service":"textile.v1.QueryService","method":"Search",)"
            R"("peer":"ipv4:127.0.0.1:5000","code":"NOT_FOUND","ms":12.346,"bytes":321,"request_id":"abc-1"})");
}

TEST(AccessLog, AppendsOneJsonLinePerRecord) {
  testing::TempDir dir("access_log");
  const auto path = dir / "access.log";
  std::ofstream(path) << "earlier line\n";
  {
    AccessLog log(path.string());
    ASSERT_TRUE(log.enabled());
    log.Write(Sample());
    RequestRecord second = Sample();
    second.code = "OK";
    log.Write(second);
  }
  std::ifstream in(path);
  std::string first, a, b;
  std::getline(in, first);
  std::getline(in, a);
  std::getline(in, b);
  EXPECT_EQ(first, "earlier line");
  EXPECT_EQ(nlohmann::json::parse(a)["code"], "NOT_FOUND");
  EXPECT_EQ(nlohmann::json::parse(b)["code"], "OK");
}

TEST(AccessLog, UnopenableFileIsNamed) {
  try {
    AccessLog log("/nonexistent-dir/access.log");
    FAIL() << "opened";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/access.log"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(AccessLog("").enabled());
}

}  // namespace
}  // namespace textile::serving
