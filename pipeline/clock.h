#pragma once
/// @file
/// The graph's time source: the steady clock, or simulated time set by the executor.

#include <atomic>
#include <chrono>
#include <cstdint>

namespace vtp {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Nanoseconds since an arbitrary epoch fixed for the run.
  virtual std::int64_t NowNs() const = 0;
};

class SteadyClock final : public Clock {
 public:
  std::int64_t NowNs() const override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
};

/// Time that moves only when the executor says so: `clock: simulated`, or `clock:
/// replay`, where it starts at the first recorded timestamp and follows the recording.
class SimulatedClock final : public Clock {
 public:
  explicit SimulatedClock(bool replay = false) : replay_(replay) {}
  /// `clock: replay`: data-paced sources (Replay) run on recorded time itself.
  bool replay() const { return replay_; }
  std::int64_t NowNs() const override { return now_ns_.load(std::memory_order_relaxed); }
  void Set(std::int64_t now_ns) { now_ns_.store(now_ns, std::memory_order_relaxed); }

 private:
  std::atomic<std::int64_t> now_ns_{0};
  bool replay_ = false;
};

}  // namespace vtp
