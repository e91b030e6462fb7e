#pragma once
/// @file
/// The graph's time source: the steady clock, or simulated time set by the executor, and
/// the offset that turns its time into UTC for what leaves the process (docs/runtime.md, "Time").

#include <atomic>
#include <chrono>
#include <cstdint>

namespace vtp {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Nanoseconds since an arbitrary epoch fixed for the run.
  virtual std::int64_t NowNs() const = 0;
  /// UTC (ns since the Unix epoch) = graph time + this, for every stamp that leaves the
  /// process (DDS headers, ROS 2 header.stamp, .vtlog records, the live view); stamps
  /// that come in (DDS samples) are mapped back by subtracting it. 0 for simulated and
  /// replayed time, whose stamps stay deterministic.
  virtual std::int64_t utc_offset_ns() const { return 0; }
};

/// steady_clock (CLOCK_MONOTONIC) in ns, read from the CPU's time-stamp counter where it
/// is invariant (~16 ns a reading here, against ~38 ns for steady_clock through
/// kvm-clock). Each thread anchors the counter to steady_clock every 100 µs of its
/// readings and refines the counter's rate from its first anchor, so a reading stays
/// within tens of ns of steady_clock and never goes back within a thread. Without an
/// invariant TSC it reads steady_clock.
std::int64_t FastSteadyNowNs();

/// system_clock - steady_clock in ns: of several steady-system-steady reading triples,
/// the one whose steady readings lie closest together, taken at their midpoint.
std::int64_t MeasureUtcOffsetNs();

/// The steady clock (read through FastSteadyNowNs); its UTC offset is measured once, when it is
/// made (the start of the run): a later step of the system clock is not followed, while NTP's
/// slewing moves both clocks alike.
class SteadyClock final : public Clock {
 public:
  SteadyClock() : utc_offset_ns_(MeasureUtcOffsetNs()) {}
  std::int64_t NowNs() const override { return FastSteadyNowNs(); }
  std::int64_t utc_offset_ns() const override { return utc_offset_ns_; }

 private:
  std::int64_t utc_offset_ns_;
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
