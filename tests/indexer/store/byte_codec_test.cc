#include "indexer/store/byte_codec.h"

#include <cstdint>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace textile::store {
namespace {

struct Pod {
  int32_t a;
  double b;
};

std::string Message() {
  ByteWriter out;
  out.Put<uint32_t>(0xdeadbeef);
  out.Put<double>(-2.5);
  out.Put(Pod{7, 1e300});
  out.PutBytes("");
  out.PutBytes(std::string("a\0b", 3));
  out.PutBytes(std::string(100000, 'x'));
  return out.Take();
}

TEST(ByteCodec, ValuesAndByteStringsRoundTripInOrder) {
  const std::string bytes = Message();
  EXPECT_EQ(bytes.size(), 4u + 8 + sizeof(Pod) + 8 + (8 + 3) + (8 + 100000));
  ByteReader in(bytes, "test message");
  EXPECT_EQ(in.Get<uint32_t>(), 0xdeadbeef);
  EXPECT_EQ(in.Get<double>(), -2.5);
  const Pod pod = in.Get<Pod>();
  EXPECT_EQ(pod.a, 7);
  EXPECT_EQ(pod.b, 1e300);
  EXPECT_EQ(in.Bytes(), "");
  EXPECT_EQ(in.Bytes(), std::string_view("a\0b", 3));  // embedded NUL kept
  EXPECT_FALSE(in.AtEnd());
  EXPECT_EQ(in.Bytes().size(), 100000u);
  EXPECT_TRUE(in.AtEnd());
  EXPECT_EQ(in.what(), "test message");
}

TEST(ByteCodec, EveryTruncationIsRefusedNamingTheMessage) {
  const std::string bytes = Message();
  // Cut at every length short of the whole: the reader must throw, never read past the end.
  for (size_t n = 0; n < bytes.size(); n += (n < 64 ? 1 : 997)) {
    ByteReader in(std::string_view(bytes).substr(0, n), "cut message");
    try {
      in.Get<uint32_t>();
      in.Get<double>();
      in.Get<Pod>();
      for (int i = 0; i < 3; ++i) in.Bytes();
      FAIL() << "read a message cut to " << n << " bytes";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "cut message: truncated message") << n;
    }
  }
}

TEST(ByteCodec, ALengthPastTheEndIsRefusedWithoutOverflow) {
  for (uint64_t length : {uint64_t{5}, uint64_t{1} << 63, ~uint64_t{0}}) {
    ByteWriter out;
    out.Put<uint64_t>(length);
    out.Put<uint32_t>(0);  // 4 bytes where `length` are claimed
    const std::string bytes = out.Take();
    ByteReader in(bytes, "lying length");
    EXPECT_THROW(in.Bytes(), std::runtime_error) << length;
  }
}

}  // namespace
}  // namespace textile::store
