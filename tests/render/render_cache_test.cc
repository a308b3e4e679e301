#include "render/render_cache.h"

#include <gtest/gtest.h>

namespace textile::render {
namespace {

std::shared_ptr<const v1::RenderResponse> Response(size_t bytes) {
  auto r = std::make_shared<v1::RenderResponse>();
  r->set_png(std::string(bytes, 'x'));
  return r;
}

TEST(RenderCache, HitsMissesAndLeastRecentlyUsedEviction) {
  RenderCache cache(3000);
  EXPECT_TRUE(cache.Get("a") == nullptr);
  cache.Put("a", Response(1000));
  cache.Put("b", Response(1000));
  ASSERT_TRUE(cache.Get("a") != nullptr);  // a is now the most recent
  cache.Put("c", Response(1000));      // over budget (keys count too): b goes
  EXPECT_TRUE(cache.Get("b") == nullptr);
  EXPECT_TRUE(cache.Get("a") != nullptr);
  EXPECT_TRUE(cache.Get("c") != nullptr);
  const auto stats = cache.stats();
  EXPECT_EQ(stats.entries, 2u);
  EXPECT_LE(stats.bytes, 3000u);
  EXPECT_EQ(stats.hits, 3u);
  EXPECT_EQ(stats.misses, 2u);
  cache.Put("huge", Response(5000));  // larger than the whole budget: not kept
  EXPECT_TRUE(cache.Get("huge") == nullptr);
  cache.Put("a", Response(10));  // replacing an entry frees its bytes
  EXPECT_EQ(cache.Get("a")->png().size(), 10u);
}

}  // namespace
}  // namespace textile::render
