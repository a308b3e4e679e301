#include "indexer/index/work_result.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace textile::index {
namespace {

TEST(WorkResult, SerializeRoundTrips) {
  WorkResult r;
  r.index = 42;
  r.status = WorkStatus::kFailed;
  r.stage = "read";
  r.cause = "missing image img1.png";
  r.content_hash = "xxh3:0123456789abcdef";
  r.pixels = 4096;
  r.rank = 3;
  r.times.Add(Stage::kFeatures, 12.5, 11.0);
  r.records = std::string("\0binary\xff", 8);
  const WorkResult back = WorkResult::Parse(r.Serialize());
  EXPECT_EQ(back.index, 42);
  EXPECT_EQ(back.status, WorkStatus::kFailed);
  EXPECT_EQ(back.cause, r.cause);
  EXPECT_EQ(back.content_hash, r.content_hash);
  EXPECT_EQ(back.rank, 3);
  EXPECT_DOUBLE_EQ(back.times.wall(Stage::kFeatures), 12.5);
  EXPECT_DOUBLE_EQ(back.times.cpu(Stage::kFeatures), 11.0);
  EXPECT_EQ(back.records, r.records);
  EXPECT_THROW(WorkResult::Parse(r.Serialize().substr(0, 30)), std::runtime_error);
}

TEST(WorkMessage, SerializeRoundTripsResultsAndBatches) {
  WorkMessage m;
  m.results.resize(2);
  m.results[0].index = 7;
  m.results[0].status = WorkStatus::kIndexed;
  m.results[1].index = 8;
  m.results[1].status = WorkStatus::kSkipped;
  store::SstBatch b;
  b.files = {{"maps", "/db/staging/j-r1-000000-maps.sst"}, {"samples", "/db/x-samples.sst"}};
  b.sample_ids = {"s7"};
  b.replaced = {{"s7", {"s7/albedo"}, {"ring/albedo/s7", "ring/normal/s7"}}};
  b.bytes = 12345;
  m.batches.push_back(b);
  const WorkMessage back = WorkMessage::Parse(m.Serialize());
  ASSERT_EQ(back.results.size(), 2u);
  EXPECT_EQ(back.results[1].index, 8);
  EXPECT_EQ(back.results[1].status, WorkStatus::kSkipped);
  ASSERT_EQ(back.batches.size(), 1u);
  EXPECT_EQ(back.batches[0].files[1].path, "/db/x-samples.sst");
  EXPECT_EQ(back.batches[0].replaced[0].feature_keys[1], "ring/normal/s7");
  EXPECT_EQ(back.batches[0].bytes, 12345u);
  const std::string bytes = m.Serialize();
  EXPECT_THROW(WorkMessage::Parse(bytes.substr(0, bytes.size() - 3)), std::runtime_error);
  EXPECT_THROW(WorkMessage::Parse(bytes + "x"), std::runtime_error);
}

}  // namespace
}  // namespace textile::index
