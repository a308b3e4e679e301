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
  r.content_hash = "fnv1a64:0123456789abcdef";
  r.pixels = 4096;
  r.rank = 3;
  r.times.features_ms = 12.5;
  r.records = std::string("\0binary\xff", 8);
  const WorkResult back = WorkResult::Parse(r.Serialize());
  EXPECT_EQ(back.index, 42);
  EXPECT_EQ(back.status, WorkStatus::kFailed);
  EXPECT_EQ(back.cause, r.cause);
  EXPECT_EQ(back.content_hash, r.content_hash);
  EXPECT_EQ(back.rank, 3);
  EXPECT_DOUBLE_EQ(back.times.features_ms, 12.5);
  EXPECT_EQ(back.records, r.records);
  EXPECT_THROW(WorkResult::Parse(r.Serialize().substr(0, 30)), std::runtime_error);
}

}  // namespace
}  // namespace textile::index
