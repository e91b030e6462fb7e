#pragma once
/// @file
/// Counters and latency histograms, written by one thread and read by any.
///
/// Each counter has a single writer (the thread that runs the stage or pops the edge),
/// so it is updated with a relaxed load and store, never a locked instruction; readers
/// (the live table, the JSON writer) take relaxed snapshots.

#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <string>

namespace vtp {

/// A monotonically increasing count with one writer.
class Counter {
 public:
  void Add(std::uint64_t n = 1) {
    value_.store(value_.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
  }
  void RaiseTo(std::uint64_t v) {
    if (v > value_.load(std::memory_order_relaxed)) value_.store(v, std::memory_order_relaxed);
  }
  void Set(std::uint64_t v) { value_.store(v, std::memory_order_relaxed); }
  std::uint64_t Get() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> value_{0};
};

/// Percentiles of a latency histogram, in nanoseconds.
struct LatencySummary {
  std::uint64_t count = 0;
  double mean_ns = 0;
  std::uint64_t p50_ns = 0, p99_ns = 0, p999_ns = 0, max_ns = 0;
};

/// Log-linear histogram of non-negative nanosecond values: 16 linear sub-buckets per
/// power of two, so a reported percentile is within 1/16 (6.25 %) of the true value, over
/// the full int64 range, in a fixed 7.5 KiB with no allocation.
class LatencyHistogram {
 public:
  static constexpr int kSubBits = 4;
  static constexpr int kSubBuckets = 1 << kSubBits;
  static constexpr int kBuckets = (64 - kSubBits + 1) * kSubBuckets;

  /// Records one value; negative values (clock skew across sources) count as 0.
  void Record(std::int64_t value_ns);
  /// Records now − origin without overflow: an origin from outside the process (a DDS
  /// sample's header, a recording) may be anything; a difference beyond int64 saturates.
  void RecordSince(std::int64_t now_ns, std::int64_t origin_ns) {
    std::int64_t d = 0;
    if (__builtin_sub_overflow(now_ns, origin_ns, &d)) {
      d = now_ns > origin_ns ? std::numeric_limits<std::int64_t>::max() : 0;
    }
    Record(d);
  }

  /// Percentiles from a snapshot of the counts.
  LatencySummary Summarize() const;

  static int BucketOf(std::uint64_t value);
  /// Upper bound of the values that land in `bucket`.
  static std::uint64_t BucketUpperBound(int bucket);

 private:
  std::array<Counter, kBuckets> counts_{};
  Counter total_;
  Counter sum_ns_;
  Counter max_ns_;
};

/// What the runtime counts for each stage.
struct StageMetrics {
  Counter processed;            // Process() calls
  Counter bad_inputs;           // malformed runtime data counted and skipped
  Counter late_frames;          // sources: deadlines missed by more than a period
  Counter wake_spin_ns;         // paced sources: time their group spun before a deadline
  Counter wake_margin_ns;       // paced sources: how early the group now asks to wake
  LatencyHistogram process_ns;  // time inside Process() (timed calls, RunOptions::timing_every)
  LatencyHistogram latency_ns;  // origin_ns → emit (or, for sinks, → end of Process)
};

/// What the runtime counts for each edge.
/// The producer's counters and the consumer's sit on separate cache lines, so the two
/// threads of a cross-group edge do not contend for them.
struct EdgeMetrics {
  // Written by the producer.
  alignas(128) Counter pushed;
  Counter dropped_oldest;
  Counter dropped_newest;
  Counter depth_high_water;
  // Written by the consumer.
  alignas(128) Counter popped;
  LatencyHistogram latency_ns;  // origin_ns → popped by the consumer
};

}  // namespace vtp
