#include "pipeline/metrics.h"

#include <bit>

namespace vtp {

int LatencyHistogram::BucketOf(std::uint64_t value) {
  if (value < static_cast<std::uint64_t>(kSubBuckets)) return static_cast<int>(value);
  const int exponent = std::bit_width(value) - 1;  // >= kSubBits
  const int sub = static_cast<int>((value >> (exponent - kSubBits)) & (kSubBuckets - 1));
  return (exponent - kSubBits + 1) * kSubBuckets + sub;
}

std::uint64_t LatencyHistogram::BucketUpperBound(int bucket) {
  if (bucket < kSubBuckets) return static_cast<std::uint64_t>(bucket);
  const int exponent = bucket / kSubBuckets + kSubBits - 1;
  const std::uint64_t sub = static_cast<std::uint64_t>(bucket % kSubBuckets);
  const int shift = exponent - kSubBits;
  const std::uint64_t lower = (static_cast<std::uint64_t>(kSubBuckets) + sub) << shift;
  return lower + ((std::uint64_t{1} << shift) - 1);
}

void LatencyHistogram::Record(std::int64_t value_ns) {
  const std::uint64_t v = value_ns < 0 ? 0 : static_cast<std::uint64_t>(value_ns);
  counts_[static_cast<std::size_t>(BucketOf(v))].Add();
  total_.Add();
  sum_ns_.Add(v);
  max_ns_.RaiseTo(v);
}

LatencySummary LatencyHistogram::Summarize() const {
  std::array<std::uint64_t, kBuckets> snapshot;
  std::uint64_t total = 0;
  for (int i = 0; i < kBuckets; ++i) {
    snapshot[static_cast<std::size_t>(i)] = counts_[static_cast<std::size_t>(i)].Get();
    total += snapshot[static_cast<std::size_t>(i)];
  }
  LatencySummary s;
  s.count = total;
  s.max_ns = max_ns_.Get();
  if (total == 0) return s;
  s.mean_ns =
      static_cast<double>(sum_ns_.Get()) / static_cast<double>(total_.Get() ? total_.Get() : 1);
  auto percentile = [&](double q) {
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(total - 1)) + 1;
    std::uint64_t seen = 0;
    for (int i = 0; i < kBuckets; ++i) {
      seen += snapshot[static_cast<std::size_t>(i)];
      if (seen >= rank) {
        const std::uint64_t upper = BucketUpperBound(i);
        return upper < s.max_ns ? upper : s.max_ns;
      }
    }
    return s.max_ns;
  };
  s.p50_ns = percentile(0.50);
  s.p99_ns = percentile(0.99);
  s.p999_ns = percentile(0.999);
  return s;
}

}  // namespace vtp
