#include "pipeline/metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace vtp {
namespace {

TEST(LatencyHistogram, SmallValuesAreExact) {
  for (std::uint64_t v = 0; v < 16; ++v) {
    EXPECT_EQ(LatencyHistogram::BucketOf(v), static_cast<int>(v));
    EXPECT_EQ(LatencyHistogram::BucketUpperBound(static_cast<int>(v)), v);
  }
}

TEST(LatencyHistogram, BucketsAreContiguousAndBoundsContainTheirValues) {
  int previous = -1;
  for (std::uint64_t v = 0; v < 200000; v += 1 + v / 64) {
    const int b = LatencyHistogram::BucketOf(v);
    EXPECT_GE(b, previous);
    EXPECT_LE(b, previous + 1) << v;
    EXPECT_GE(LatencyHistogram::BucketUpperBound(b), v);
    if (b > 0) {
      EXPECT_LT(LatencyHistogram::BucketUpperBound(b - 1), v);
    }
    previous = b;
  }
  EXPECT_LT(LatencyHistogram::BucketOf(UINT64_MAX), LatencyHistogram::kBuckets);
}

TEST(LatencyHistogram, PercentilesWithinOneSixteenth) {
  LatencyHistogram h;
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> dist(10.0, 1.5);
  std::vector<std::int64_t> values;
  for (int i = 0; i < 100000; ++i) {
    values.push_back(static_cast<std::int64_t>(dist(rng)));
    h.Record(values.back());
  }
  std::sort(values.begin(), values.end());
  const LatencySummary s = h.Summarize();
  EXPECT_EQ(s.count, values.size());
  EXPECT_EQ(s.max_ns, static_cast<std::uint64_t>(values.back()));
  auto exact = [&](double q) {
    return static_cast<double>(values[static_cast<std::size_t>(q * (values.size() - 1))]);
  };
  EXPECT_NEAR(static_cast<double>(s.p50_ns), exact(0.50), exact(0.50) / 16 + 1);
  EXPECT_NEAR(static_cast<double>(s.p99_ns), exact(0.99), exact(0.99) / 16 + 1);
  EXPECT_NEAR(static_cast<double>(s.p999_ns), exact(0.999), exact(0.999) / 16 + 1);
}

TEST(LatencyHistogram, NegativeCountsAsZeroAndEmptyIsZero) {
  LatencyHistogram h;
  EXPECT_EQ(h.Summarize().count, 0u);
  h.Record(-5);
  const LatencySummary s = h.Summarize();
  EXPECT_EQ(s.count, 1u);
  EXPECT_EQ(s.p50_ns, 0u);
  EXPECT_EQ(s.max_ns, 0u);
}

TEST(Counter, AddAndRaise) {
  Counter c;
  c.Add();
  c.Add(4);
  EXPECT_EQ(c.Get(), 5u);
  c.RaiseTo(3);
  EXPECT_EQ(c.Get(), 5u);
  c.RaiseTo(9);
  EXPECT_EQ(c.Get(), 9u);
}

}  // namespace
}  // namespace vtp
