// The graph's steady clock read through the time-stamp counter (FastSteadyNowNs) against
// steady_clock itself, and the executor's learned wake-up margin (WakeMargin). This test
// carries the "concurrency" label (threads read the clock at once), so it runs under TSan.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <random>
#include <thread>
#include <vector>

#include "pipeline/clock.h"
#include "pipeline/wake_margin.h"

namespace vtp {
namespace {

// How far outside the steady_clock readings around it a reading may lie: the counter's
// interpolation error, plus, under the sanitizers, their slow clock_gettime interceptor
// (several µs), which blurs when the steady reading itself was taken.
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr std::int64_t kSlackNs = 20'000;
#else
constexpr std::int64_t kSlackNs = 2'000;
#endif

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// Each reading lies between the steady_clock readings around it (within `slack_ns`, the
/// counter's interpolation error) and never goes back; returns the worst distance found.
std::int64_t CheckAgainstSteady(int readings, std::int64_t slack_ns, bool& ok) {
  std::int64_t worst = 0;
  std::int64_t previous = FastSteadyNowNs();
  ok = true;
  for (int i = 0; i < readings; ++i) {
    const std::int64_t before = SteadyNs();
    const std::int64_t fast = FastSteadyNowNs();
    const std::int64_t after = SteadyNs();
    const std::int64_t outside = std::max<std::int64_t>({before - fast, fast - after, 0});
    worst = std::max(worst, outside);
    if (outside > slack_ns || fast < previous) ok = false;
    previous = fast;
    if (i % 1000 == 999) std::this_thread::sleep_for(std::chrono::microseconds(300));
  }
  return worst;
}

TEST(FastSteadyClock, FollowsSteadyClockAndNeverGoesBack) {
  bool ok = false;
  const std::int64_t worst = CheckAgainstSteady(20'000, kSlackNs, ok);
  EXPECT_TRUE(ok) << "a reading " << worst << " ns outside the steady_clock readings around it";
}

TEST(FastSteadyClock, EveryThreadAgrees) {
  std::vector<std::thread> threads;
  std::vector<char> ok(4, 0);
  std::vector<std::int64_t> worst(4, 0);
  for (std::size_t t = 0; t < ok.size(); ++t) {
    threads.emplace_back([&ok, &worst, t] {
      bool good = false;
      worst[t] = CheckAgainstSteady(5'000, kSlackNs, good);
      ok[t] = good ? 1 : 0;
    });
  }
  for (std::thread& t : threads) t.join();
  for (std::size_t t = 0; t < ok.size(); ++t) {
    EXPECT_EQ(ok[t], 1) << "thread " << t << ": a reading " << worst[t]
                        << " ns outside the steady_clock readings around it, or going back";
  }
}

TEST(FastSteadyClock, SteadyClockClassReadsIt) {
  const SteadyClock clock;
  const std::int64_t before = SteadyNs();
  const std::int64_t now = clock.NowNs();
  const std::int64_t after = SteadyNs();
  EXPECT_GE(now, before - kSlackNs);
  EXPECT_LE(now, after + kSlackNs);
}

TEST(WakeMargin, SettlesAtTheOvershootsNinetyFifthPercentile) {
  // Overshoots uniform in [20, 60] µs: the 95th percentile is 58 µs.
  WakeMargin margin(10'000, 200'000);
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::int64_t> overshoot(20'000, 60'000);
  for (int i = 0; i < 20'000; ++i) margin.Observe(overshoot(rng));
  const std::int64_t expected = 58'000 + WakeMargin::kGuardNs;
  EXPECT_NEAR(static_cast<double>(margin.margin_ns()), static_cast<double>(expected), 2'000.0);
}

TEST(WakeMargin, NeverAsksEarlierThanItsCap) {
  WakeMargin margin(10'000, 50'000);
  for (int i = 0; i < 10'000; ++i) margin.Observe(500'000);
  EXPECT_EQ(margin.margin_ns(), 50'000);
  for (int i = 0; i < 100'000; ++i) margin.Observe(0);
  EXPECT_EQ(margin.margin_ns(), WakeMargin::kMinNs + 0 * WakeMargin::kGuardNs);
}

}  // namespace
}  // namespace vtp
