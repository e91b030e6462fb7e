#pragma once
/// @file
/// How early a parked thread must ask to be woken so that it is running at a deadline.

#include <algorithm>
#include <cstdint>

namespace vtp {

/// Learns the timer's overshoot (how long after the asked-for time a parked thread runs
/// again) and keeps as margin its 95th percentile plus a small guard, within
/// [kMinNs, max]: the thread parks until deadline − margin and spins the rest, so it
/// spins margin − overshoot per deadline. The percentile is a streaming estimate: each
/// overshoot above it raises it by 0.95 µs, each below lowers it by 0.05 µs, which
/// settles where 5 % lie above.
class WakeMargin {
 public:
  static constexpr std::int64_t kMinNs = 2'000;
  static constexpr std::int64_t kGuardNs = 2'000;
  static constexpr std::int64_t kStepNs = 1'000;

  WakeMargin(std::int64_t initial_ns, std::int64_t max_ns)
      : max_ns_(std::max(max_ns, kMinNs)), estimate_ns_(initial_ns) {}

  std::int64_t margin_ns() const { return std::clamp(estimate_ns_ + kGuardNs, kMinNs, max_ns_); }
  std::int64_t max_ns() const { return max_ns_; }

  /// One wake-up: it ran `overshoot_ns` after the time it asked for.
  void Observe(std::int64_t overshoot_ns) {
    if (overshoot_ns > estimate_ns_) {
      estimate_ns_ += kStepNs * 95 / 100;
    } else {
      estimate_ns_ -= kStepNs * 5 / 100;
    }
    // Never far beyond what the margin can use, so that it comes back down quickly.
    estimate_ns_ = std::clamp<std::int64_t>(estimate_ns_, 0, max_ns_);
  }

 private:
  std::int64_t max_ns_;
  std::int64_t estimate_ns_;
};

}  // namespace vtp
