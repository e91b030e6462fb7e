#include "schemas/header_convert.h"

#include <gtest/gtest.h>

#include <limits>

namespace vtp {
namespace {

struct Dummy {
  int value = 0;
};

TEST(HeaderConvert, RoundTripsThroughBytes) {
  Message<Dummy> in{{7}, 123456789012ULL, -5, std::numeric_limits<std::int64_t>::max()};
  const v1::Header header = ToProtoHeader(in, "left_sensor", "left_array.frames");
  std::string bytes;
  ASSERT_TRUE(header.SerializeToString(&bytes));
  v1::Header parsed;
  ASSERT_TRUE(parsed.ParseFromString(bytes));
  EXPECT_EQ(parsed.frame_id(), "left_sensor");
  EXPECT_EQ(parsed.source(), "left_array.frames");
  Message<Dummy> out;
  FromProtoHeader(parsed, out);
  EXPECT_EQ(out.seq, in.seq);
  EXPECT_EQ(out.stamp_ns, in.stamp_ns);
  EXPECT_EQ(out.origin_ns, in.origin_ns);
  EXPECT_EQ(out.payload.value, 0);  // payload is not part of the header
}

TEST(HeaderConvert, TruncatedBytesDoNotParse) {
  Message<Dummy> in{{1}, 1ULL << 40, 1LL << 50, 1LL << 51};
  std::string bytes;
  ASSERT_TRUE(ToProtoHeader(in, "f", "s.p").SerializeToString(&bytes));
  v1::Header parsed;
  EXPECT_FALSE(parsed.ParseFromString(bytes.substr(0, bytes.size() - 2)));
}

}  // namespace
}  // namespace vtp
