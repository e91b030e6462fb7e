#include "pipeline/device_clock_sync.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>

namespace vtp {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kUs = 1'000;

/// A synthetic device and transport: the device samples at `rate_hz` (host time), stamps
/// with a clock of nominal `ticks_per_s` that is off by `drift_ppm` (+ `ramp_ppm_per_s`
/// · t), wraps at `wrap`; the host receives each frame `latency_ns` + `extra_ns` +
/// Exp(`jitter_mean_ns`) later, in order (a FIFO), and every second a `stall_ns` stall
/// delivers the frames sampled during it together.
struct Scenario {
  std::string name;
  double drift_ppm = 0;
  double rate_hz = 1000;
  double ticks_per_s = 1e6;
  std::uint64_t wrap = std::uint64_t{1} << 32;
  std::uint64_t start_ticks = (std::uint64_t{1} << 32) - 5'000'000;  // wraps at 5 s
  std::int64_t latency_ns = 300 * kUs;
  double jitter_mean_ns = 200 * kUs;
  std::int64_t extra_ns = 0;  ///< a delay every frame has, unknown to the estimator
  std::int64_t stall_ns = 20 * kMs;
  double ramp_ppm_per_s = 0;
  double seconds = 10;
  double reset_at_s = -1;                 ///< the device restarts its clock then (-1: never)
  std::uint64_t reset_ticks = 0;          ///< from this tick count
  double glitch_at_s = -1;                ///< one frame's stamp is 5 ms early then
  double gap_from_s = -1, gap_to_s = -1;  ///< no frames in between (the cable was out)
  std::uint64_t seed = 1;
};

struct Result {
  double max_abs_err_us = 0;  ///< over seconds 2..end, but 2 s after a reset
  double mean_err_us = 0;
  double max_dev_from_mean_us = 0;
  bool never_late = true;  ///< every estimate <= receive - latency
  DeviceClockSync::Counters counters;
  double drift_ppm = 0;  ///< the estimator's, at the end
};

Result Simulate(const Scenario& s, DeviceClockSync::Options o = {}) {
  o.ticks_per_s = s.ticks_per_s;
  o.wrap_ticks = s.wrap;
  o.min_latency_ns = s.latency_ns;
  DeviceClockSync sync(o);
  std::mt19937_64 rng(s.seed);
  std::exponential_distribution<double> jitter(1.0 / s.jitter_mean_ns);
  const std::int64_t t0 = 123'456'789'000;  // the host clock's epoch is arbitrary
  std::int64_t last_receive = 0;
  double sum = 0, n = 0;
  std::vector<double> errs;
  Result res;
  const auto frames = static_cast<std::int64_t>(s.seconds * s.rate_hz);
  for (std::int64_t k = 0; k < frames; ++k) {
    const double tau = static_cast<double>(k) / s.rate_hz;  // true sample time, s
    if (tau >= s.gap_from_s && tau < s.gap_to_s) continue;
    const bool after_reset = s.reset_at_s >= 0 && tau >= s.reset_at_s;
    const double since = after_reset ? tau - s.reset_at_s : tau;
    const double device_s =
        since * (1 + s.drift_ppm * 1e-6) + 0.5 * s.ramp_ppm_per_s * 1e-6 * since * since;
    std::uint64_t ticks = (after_reset ? s.reset_ticks : s.start_ticks) +
                          static_cast<std::uint64_t>(std::floor(device_s * s.ticks_per_s));
    if (s.glitch_at_s >= 0 && k == static_cast<std::int64_t>(s.glitch_at_s * s.rate_hz)) {
      ticks += static_cast<std::uint64_t>(0.005 * s.ticks_per_s);
    }
    if (s.wrap != 0) ticks %= s.wrap;
    const std::int64_t sample = t0 + std::llround(tau * 1e9);
    std::int64_t receive = sample + s.latency_ns + s.extra_ns + std::llround(jitter(rng));
    const std::int64_t phase = (sample - t0) % 1'000'000'000;
    if (phase >= 500 * kMs && phase < 500 * kMs + s.stall_ns) {  // the stall: together
      receive =
          std::max(receive, sample - phase + 500 * kMs + s.stall_ns + s.latency_ns + s.extra_ns);
    }
    receive = std::max(receive, last_receive + 1);  // a stream: in order
    last_receive = receive;
    const std::int64_t est = sync.HostNs(ticks, receive);
    if (est > receive - s.latency_ns) res.never_late = false;
    const bool glitch = s.glitch_at_s >= 0 && std::abs(tau - s.glitch_at_s) < 0.5 / s.rate_hz;
    const bool settling = tau < 2 || (after_reset && tau < s.reset_at_s + 2) ||
                          (s.gap_to_s > 0 && tau >= s.gap_to_s && tau < s.gap_to_s + 0.1);
    if (settling || glitch) continue;
    const double err = static_cast<double>(est - sample) / 1e3;
    errs.push_back(err);
    res.max_abs_err_us = std::max(res.max_abs_err_us, std::abs(err));
    sum += err;
    n += 1;
  }
  res.mean_err_us = n > 0 ? sum / n : 0;
  for (double e : errs) {
    res.max_dev_from_mean_us = std::max(res.max_dev_from_mean_us, std::abs(e - res.mean_err_us));
  }
  res.counters = sync.counters();
  res.drift_ppm = sync.drift_ppm();
  std::printf(
      "%-34s max |error| %6.2f us, mean %+7.2f us, drift fit %+8.2f ppm, "
      "resets %llu, wraps %llu, outliers %llu/%llu\n",
      s.name.c_str(), res.max_abs_err_us, res.mean_err_us, res.drift_ppm,
      static_cast<unsigned long long>(res.counters.resets),
      static_cast<unsigned long long>(res.counters.wraps),
      static_cast<unsigned long long>(res.counters.early_outliers),
      static_cast<unsigned long long>(res.counters.late_outliers));
  return res;
}

constexpr double kBoundUs = 50;  // the goal
// The steady-drift scenarios hold 2x the published worst (docs/sensors.md: 1.3-3.3 us).
constexpr double kPublishedBoundUs = 7;

TEST(DeviceClockSync, DriftRateOffsetJitterBurstsWrap) {
  std::uint64_t seed = 10;
  for (double drift : {-100.0, 0.0, 100.0}) {
    for (double rate : {1000.0, 1900.0}) {
      Scenario s;
      s.name = "drift " + std::to_string(static_cast<int>(drift)) + " ppm, " +
               std::to_string(static_cast<int>(rate)) + " Hz";
      s.drift_ppm = drift;
      s.rate_hz = rate;
      s.seed = ++seed;
      const Result r = Simulate(s);
      EXPECT_LT(r.max_abs_err_us, kPublishedBoundUs) << s.name;
      EXPECT_TRUE(r.never_late) << s.name;
      EXPECT_EQ(r.counters.resets, 0u) << s.name;
      EXPECT_EQ(r.counters.wraps, 1u) << s.name;
      EXPECT_NEAR(r.drift_ppm, drift, 2.0) << s.name;
    }
  }
}

TEST(DeviceClockSync, FastWrapEverySecond) {
  Scenario s;
  s.name = "2^20-tick wrap, +100 ppm, 1900 Hz";
  s.wrap = std::uint64_t{1} << 20;  // 1.05 s at 1 MHz
  s.start_ticks = 12345;
  s.drift_ppm = 100;
  s.rate_hz = 1900;
  const Result r = Simulate(s);
  EXPECT_LT(r.max_abs_err_us, kPublishedBoundUs);
  EXPECT_EQ(r.counters.wraps, 9u);
  EXPECT_EQ(r.counters.resets, 0u);
}

TEST(DeviceClockSync, LongGapBridgesMissedWraps) {
  Scenario s;
  s.name = "6 s gap over a 4.2 s wrap";
  s.wrap = std::uint64_t{1} << 22;  // 4.19 s at 1 MHz
  s.start_ticks = 0;
  s.drift_ppm = -80;
  s.seconds = 14;
  s.gap_from_s = 3;
  s.gap_to_s = 9;
  const Result r = Simulate(s);
  EXPECT_LT(r.max_abs_err_us, kPublishedBoundUs);
  EXPECT_EQ(r.counters.wraps, 3u);
  EXPECT_EQ(r.counters.resets, 0u);
}

TEST(DeviceClockSync, DeviceResetBackwardsRestartsTheEstimate) {
  Scenario s;
  s.name = "reset at 6 s (ticks back to 0)";
  s.drift_ppm = -100;
  s.seconds = 13;
  s.reset_at_s = 6;
  s.reset_ticks = 0;
  const Result r = Simulate(s);
  EXPECT_LT(r.max_abs_err_us, kPublishedBoundUs);
  EXPECT_EQ(r.counters.resets, 1u);
  EXPECT_TRUE(r.never_late);
}

TEST(DeviceClockSync, DeviceTimeJumpForwardRestartsTheEstimate) {
  Scenario s;
  s.name = "jump +1000 s at 5 s, 64-bit ticks";
  s.wrap = 0;
  s.start_ticks = 5'000'000'000;
  s.drift_ppm = 60;
  s.rate_hz = 1900;
  s.seconds = 12;
  s.reset_at_s = 5;
  s.reset_ticks = s.start_ticks + 1005'000'000;
  const Result r = Simulate(s);
  EXPECT_LT(r.max_abs_err_us, kPublishedBoundUs);
  EXPECT_EQ(r.counters.resets, 1u);
}

TEST(DeviceClockSync, OneBadStampIsRejectedNotFitted) {
  Scenario s;
  s.name = "one stamp 5 ms early at 4 s";
  s.drift_ppm = 30;
  s.glitch_at_s = 4;
  const Result r = Simulate(s);
  EXPECT_LT(r.max_abs_err_us, kPublishedBoundUs);
  EXPECT_EQ(r.counters.early_outliers, 1u);
  EXPECT_EQ(r.counters.resets, 0u);
}

TEST(DeviceClockSync, WindowFollowsChangingDrift) {
  Scenario s;
  s.name = "drift -100 -> +100 ppm over 20 s";
  s.drift_ppm = -100;
  s.ramp_ppm_per_s = 10;
  s.seconds = 20;
  const Result r = Simulate(s);
  EXPECT_LT(r.max_abs_err_us, kBoundUs);
  EXPECT_EQ(r.counters.resets, 0u);
  // y = receive - device time is concave here: its lower hull is the window's chord, so
  // the fitted rate is the window's mean (0..+100 ppm over the last 10 s).
  EXPECT_NEAR(r.drift_ppm, 50, 10);
  // Without forgetting, the chord spans all 20 s and the estimate lags further.
  DeviceClockSync::Options all;
  all.window_ns = 1000'000 * kMs;
  s.name = "the same, never forgetting";
  const Result r_all = Simulate(s, all);
  EXPECT_NEAR(r_all.drift_ppm, 0, 10);
  EXPECT_GT(r_all.max_abs_err_us, r.max_abs_err_us);
  // The other way (y convex: the hull follows the curve), the edge 1 s back is a tangent.
  s.name = "drift +100 -> -100 ppm over 20 s";
  s.drift_ppm = 100;
  s.ramp_ppm_per_s = -10;
  const Result down = Simulate(s);
  EXPECT_LT(down.max_abs_err_us, kBoundUs);
  EXPECT_NEAR(down.drift_ppm, -90, 10);
}

// The information limit: a delay every frame has looks like a clock offset. With the
// jitter's minimum never reached (every frame >= latency + X), the estimate is late by X.
TEST(DeviceClockSync, UnseenConstantLatencyIsTheRemainingError) {
  for (std::int64_t extra_us : {100, 500, 2000}) {
    Scenario s;
    s.name = "unseen latency " + std::to_string(extra_us) + " us";
    s.drift_ppm = 50;
    s.extra_ns = extra_us * kUs;
    const Result r = Simulate(s);
    EXPECT_NEAR(r.mean_err_us, static_cast<double>(extra_us), 5.0) << s.name;
    EXPECT_LT(r.max_dev_from_mean_us, 20.0) << s.name;
    EXPECT_EQ(r.counters.resets, 0u) << s.name;
  }
}

TEST(DeviceClockSync, NeverLaterThanReceiveAndCountsFrames) {
  DeviceClockSync::Options o;
  o.min_latency_ns = 100 * kUs;
  DeviceClockSync sync(o);
  EXPECT_EQ(sync.HostNs(1000, 5 * kMs), 5 * kMs - 100 * kUs);
  // A frame that arrives faster than the first: the estimate follows it down.
  EXPECT_LE(sync.HostNs(2000, 5 * kMs + 900 * kUs), 5 * kMs + 800 * kUs);
  EXPECT_EQ(sync.counters().frames, 2u);
  EXPECT_EQ(sync.counters().fitted, 2u);
}

TEST(DeviceClockSync, RejectsBadOptions) {
  DeviceClockSync::Options o;
  o.ticks_per_s = 0;
  EXPECT_THROW(DeviceClockSync{o}, std::invalid_argument);
  o = {};
  o.bin_ns = 0;
  EXPECT_THROW(DeviceClockSync{o}, std::invalid_argument);
}

}  // namespace
}  // namespace vtp
