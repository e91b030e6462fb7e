#pragma once
/// @file
/// The round trip every conversion test makes: in-process value → proto → bytes → proto
/// → in-process value, failing the test if any step does.

#include <string>

#include <gtest/gtest.h>

namespace vtp::testing {

template <class T, class P>
T RoundTrip(const T& in) {
  P proto;
  ToProto(in, &proto);
  std::string bytes;
  EXPECT_TRUE(proto.SerializeToString(&bytes));
  P parsed;
  EXPECT_TRUE(parsed.ParseFromString(bytes));
  T out;
  std::string why;
  EXPECT_TRUE(FromProto(parsed, &out, &why)) << why;
  return out;
}

}  // namespace vtp::testing
