#include "indexer/serving/telemetry.h"

#include <string>
#include <vector>

#include <httplib.h>
#include <gtest/gtest.h>

namespace textile::serving {
namespace {

RequestRecord Call(const std::string& code, double ms) {
  return {"textile.v1.RenderService", "Render", "peer", code, ms, 10, "id"};
}

TEST(Telemetry, CountsTimesAndReadsTheServersFigures) {
  Telemetry telemetry({});
  double samples = 7;
  telemetry.AddGauge("textile_catalogue_samples", "samples", [&] { return samples; });
  double hits = 3;
  telemetry.AddCounter("textile_render_cache_hits_total", "hits", [&] { return hits; });
  for (const char* code : {"OK", "OK", "RESOURCE_EXHAUSTED"}) {
    telemetry.RequestStarted();
    telemetry.Record(Call(code, 2.0));
  }
  telemetry.RequestStarted();  // one still running
  samples = 9;
  hits = 5;
  const std::string text = telemetry.Exposition();
  const auto has = [&](const std::string& line) { return text.find(line + "\n") != std::string::npos; };
  EXPECT_TRUE(has(R"(textile_requests_total{code="OK",method="Render",service="textile.v1.RenderService"} 2)")) << text;
  EXPECT_TRUE(has(R"(textile_requests_rejected_total{method="Render",service="textile.v1.RenderService"} 1)")) << text;
  EXPECT_TRUE(has(R"(textile_request_duration_seconds_count{method="Render",service="textile.v1.RenderService"} 3)"));
  // 2 ms lands in the 2.5 ms bucket, not the 1 ms one.
  EXPECT_TRUE(has(R"(textile_request_duration_seconds_bucket{method="Render",service="textile.v1.RenderService",le="0.001"} 0)"));
  EXPECT_TRUE(has(R"(textile_request_duration_seconds_bucket{method="Render",service="textile.v1.RenderService",le="0.0025"} 3)"));
  EXPECT_TRUE(has("textile_requests_in_flight 1")) << text;
  EXPECT_TRUE(has("textile_catalogue_samples 9")) << text;
  EXPECT_TRUE(has("textile_render_cache_hits_total 5")) << text;
}

TEST(Telemetry, RequestIdKeepsAUsableOneAndMakesTheRest) {
  EXPECT_EQ(Telemetry::RequestId("trace-1.a_B"), "trace-1.a_B");
  for (const std::string& bad : std::vector<std::string>{"", "has space", "quote\"", std::string(65, 'a')}) {
    const std::string made = Telemetry::RequestId(bad);
    EXPECT_EQ(made.size(), 16u) << bad;
    EXPECT_EQ(made.find_first_not_of("0123456789abcdef"), std::string::npos) << made;
  }
  EXPECT_NE(Telemetry::RequestId(), Telemetry::RequestId());
}

TEST(Telemetry, ServesMetricsOverHttp) {
  Telemetry telemetry({"127.0.0.1:0", ""});
  telemetry.AddGauge("textile_catalogue_samples", "samples", [] { return 18.0; });
  const std::string address = telemetry.Start();
  ASSERT_EQ(address.rfind("127.0.0.1:", 0), 0u) << address;
  httplib::Client client("http://" + address);
  auto result = client.Get("/metrics");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 200);
  EXPECT_EQ(result->get_header_value("Content-Type").rfind("text/plain; version=0.0.4", 0), 0u);
  EXPECT_NE(result->body.find("textile_catalogue_samples 18"), std::string::npos) << result->body;
}

TEST(Telemetry, AnAddressInUseIsNamed) {
  Telemetry first({"127.0.0.1:0", ""});
  const std::string taken = first.Start();
  Telemetry second({taken, ""});
  try {
    second.Start();
    FAIL() << "bound " << taken << " twice";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(taken), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace textile::serving
