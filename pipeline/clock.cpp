#include "pipeline/clock.h"

#include <chrono>
#include <limits>

#if defined(__x86_64__)
#include <cpuid.h>
#include <x86intrin.h>
#endif

namespace vtp {

namespace {

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

#if defined(__x86_64__)

constexpr std::int64_t kReanchorNs = 100'000;        // a thread re-reads steady_clock this often
constexpr std::int64_t kRefineAfterNs = 10'000'000;  // then takes its rate from its anchors
constexpr std::int64_t kCalibrationNs = 200'000;     // the first estimate of the rate
constexpr int kAnchorTries = 4;
constexpr double kTightAnchorNs = 1'000;  // an anchor whose reads took less is trusted

/// The counter's rate, estimated once per process; unusable without an invariant TSC.
struct TscRate {
  bool usable = false;
  double ns_per_tick = 0;
};

bool HasInvariantTsc() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  return __get_cpuid(0x80000007u, &a, &b, &c, &d) != 0 && (d & (1u << 8)) != 0;
}

/// A counter reading and the steady_clock reading taken at the same moment: the
/// tightest of a few counter-steady-counter triples, so that a preemption between the
/// two reads (which would misplace the pair by as long as it lasted) is not taken.
void SimultaneousReadings(std::uint64_t& tsc, std::int64_t& ns) {
  std::uint64_t width = ~std::uint64_t{0};
  for (int i = 0; i < 8; ++i) {
    const std::uint64_t before = __rdtsc();
    const std::int64_t steady = SteadyNs();
    const std::uint64_t after = __rdtsc();
    if (after >= before && after - before < width) {
      width = after - before;
      tsc = before + width / 2;
      ns = steady;
    }
  }
}

TscRate MeasureTscRate() {
  TscRate rate;
  if (!HasInvariantTsc()) return rate;
  // Both ends from simultaneous readings: one preemption between a lone pair of reads at
  // either end misjudged the rate by as much as it lasted over the 200 us (tens of per
  // cent on a loaded machine, and readings tens of us off until a thread's own rate).
  std::uint64_t c0 = 0, c1 = 0;
  std::int64_t t0 = 0, t1 = 0;
  SimultaneousReadings(c0, t0);
  while (SteadyNs() - t0 < kCalibrationNs) {
  }
  SimultaneousReadings(c1, t1);
  if (c1 <= c0 || t1 <= t0) return rate;
  rate.ns_per_tick = static_cast<double>(t1 - t0) / static_cast<double>(c1 - c0);
  rate.usable = rate.ns_per_tick > 0.01 && rate.ns_per_tick < 100.0;
  return rate;
}

const TscRate& Rate() {
  static const TscRate rate = MeasureTscRate();
  return rate;
}

/// One thread's mapping from the counter to steady_clock.
struct TscAnchor {
  bool set = false;
  std::uint64_t tsc = 0;
  std::int64_t ns = 0;
  std::uint64_t first_tsc = 0;
  std::int64_t first_ns = 0;
  double ns_per_tick = 0;
  std::uint64_t reanchor_ticks = 0;
  std::int64_t last_ns = std::numeric_limits<std::int64_t>::min();
};
thread_local TscAnchor t_anchor;

std::int64_t Reanchor(TscAnchor& a) {
  // The tightest of a few counter-steady-counter triples: a preemption inside one would
  // otherwise misplace the anchor by as long as it lasted.
  std::uint64_t tsc = 0;
  std::int64_t ns = 0;
  std::uint64_t width = ~std::uint64_t{0};
  for (int i = 0; i < kAnchorTries; ++i) {
    const std::uint64_t before = __rdtsc();
    const std::int64_t steady = SteadyNs();
    const std::uint64_t after = __rdtsc();
    if (after - before < width) {
      width = after - before;
      tsc = before + width / 2;
      ns = steady;
    }
    if (static_cast<double>(width) * Rate().ns_per_tick < kTightAnchorNs) break;
  }
  const bool tight = static_cast<double>(width) * Rate().ns_per_tick < kTightAnchorNs;
  if (!a.set) {
    a.set = true;
    a.ns_per_tick = Rate().ns_per_tick;
  }
  if (tight && a.first_tsc == 0) {  // the rate is measured from the first tight anchor
    a.first_tsc = tsc;
    a.first_ns = ns;
  } else if (tight && ns - a.first_ns >= kRefineAfterNs && tsc > a.first_tsc) {
    a.ns_per_tick = static_cast<double>(ns - a.first_ns) / static_cast<double>(tsc - a.first_tsc);
  }
  a.tsc = tsc;
  a.ns = ns;
  a.reanchor_ticks = static_cast<std::uint64_t>(static_cast<double>(kReanchorNs) / a.ns_per_tick);
  return ns;
}

#endif

}  // namespace

std::int64_t FastSteadyNowNs() {
#if defined(__x86_64__)
  if (!Rate().usable) return SteadyNs();
  TscAnchor& a = t_anchor;
  const std::uint64_t tsc = __rdtsc();
  // Unsigned: a counter behind the anchor (another core's) re-anchors too.
  const std::int64_t ns =
      !a.set || tsc - a.tsc >= a.reanchor_ticks
          ? Reanchor(a)
          : a.ns + static_cast<std::int64_t>(static_cast<double>(tsc - a.tsc) * a.ns_per_tick);
  a.last_ns = ns > a.last_ns ? ns : a.last_ns;
  return a.last_ns;
#else
  return SteadyNs();
#endif
}

std::int64_t MeasureUtcOffsetNs() {
  using std::chrono::nanoseconds;
  const auto ns = [](auto time_point) {
    return std::chrono::duration_cast<nanoseconds>(time_point.time_since_epoch()).count();
  };
  std::int64_t best_width = std::numeric_limits<std::int64_t>::max();
  std::int64_t offset = 0;
  for (int i = 0; i < 9; ++i) {
    const std::int64_t before = ns(std::chrono::steady_clock::now());
    const std::int64_t utc = ns(std::chrono::system_clock::now());
    const std::int64_t after = ns(std::chrono::steady_clock::now());
    if (after - before < best_width) {
      best_width = after - before;
      offset = utc - (before + (after - before) / 2);
    }
  }
  return offset;
}

}  // namespace vtp
