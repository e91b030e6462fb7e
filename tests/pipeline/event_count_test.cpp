// GCC's ThreadSanitizer does not instrument std::atomic_thread_fence, which
// EventCount uses, and says so with -Wtsan (an error under -Werror). The fences still
// execute; TSan just cannot reason about them. See the report on event_count.h.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic ignored "-Wtsan"
#endif

#include "pipeline/event_count.h"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "pipeline/ring_buffer.h"

#if defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define VTP_EVENT_COUNT_TEST_TSAN 1
#endif
#endif
#if defined(__SANITIZE_THREAD__)
#define VTP_EVENT_COUNT_TEST_TSAN 1
#endif

namespace vtp {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::nanoseconds;

#ifdef VTP_EVENT_COUNT_TEST_TSAN
constexpr int kPingPongRounds = 20'000;
constexpr std::uint64_t kRingItems = 100'000;
#else
constexpr int kPingPongRounds = 20'000;
constexpr std::uint64_t kRingItems = 200'000;
#endif

// Waits use this timeout rather than none, so that a lost wake-up shows up as a slow
// wake (counted and reported) instead of hanging the test. The partner always answers
// within microseconds, so reaching it means nobody woke us.
constexpr std::int64_t kLostWakeupTimeoutNs = 2'000'000'000;  // 2 s

struct WaitStats {
  int parks = 0;       // times Wait() was called (the waiter really parked)
  int slow_wakes = 0;  // Wait() returned only after kLostWakeupTimeoutNs
};

// After this many slow wakes in one WaitUntil the condition is taken to be never
// coming, so that a broken EventCount fails the test instead of hanging it.
constexpr int kMaxSlowWakes = 3;

// The waiter's half of the protocol: announce, re-check, then park or withdraw.
// Returns true when `ready()` holds, false when giving up.
template <class Ready>
bool WaitUntil(EventCount& event_count, Ready ready, WaitStats& stats) {
  int slow_wakes = 0;
  while (!ready()) {
    const EventCount::Key key = event_count.PrepareWait();
    if (ready()) {
      event_count.CancelWait(key);
      return true;
    }
    ++stats.parks;
    const Clock::time_point start = Clock::now();
    event_count.Wait(key, kLostWakeupTimeoutNs);
    if (Clock::now() - start >= nanoseconds(kLostWakeupTimeoutNs)) {
      ++stats.slow_wakes;
      if (++slow_wakes >= kMaxSlowWakes) return ready();
    }
  }
  return true;
}

// Whether NotifyIfWaiting would see a waiter announced since the last notify. Observes
// the waiter count without private access: the epoch (the key) changes only when a
// notify found a waiter. (A notify it makes takes the announcements with it.)
bool HasWaiters(EventCount& event_count) {
  const EventCount::Key before = event_count.PrepareWait();
  event_count.CancelWait(before);
  // Our own announcement is withdrawn; any remaining waiter makes this notify real.
  event_count.NotifyIfWaiting();
  const EventCount::Key after = event_count.PrepareWait();
  event_count.CancelWait(after);
  return after != before;
}

TEST(EventCountTest, NotifyWithoutWaitersIsANoOp) {
  EventCount event_count;
  const EventCount::Key key = event_count.PrepareWait();
  event_count.CancelWait(key);
  for (int i = 0; i < 10; ++i) event_count.NotifyIfWaiting();
  const EventCount::Key again = event_count.PrepareWait();
  EXPECT_EQ(again, key) << "no waiter: the epoch must not move";
  event_count.CancelWait(again);
  EXPECT_FALSE(HasWaiters(event_count));
}

TEST(EventCountTest, NotifyAllAlwaysAdvancesTheEpoch) {
  EventCount event_count;
  const EventCount::Key key = event_count.PrepareWait();
  event_count.CancelWait(key);
  event_count.NotifyAll();
  const EventCount::Key next = event_count.PrepareWait();
  event_count.CancelWait(next);
  EXPECT_NE(next, key);
}

TEST(EventCountTest, NotifyBetweenPrepareAndWaitIsNotLost) {
  EventCount event_count;
  const EventCount::Key key = event_count.PrepareWait();
  EXPECT_TRUE(HasWaiters(event_count)) << "PrepareWait must make the waiter visible";
  // HasWaiters' notify already advanced the epoch; notify once more for clarity.
  event_count.NotifyIfWaiting();
  const Clock::time_point start = Clock::now();
  event_count.Wait(key, /*timeout_ns=*/10'000'000'000);  // must not sleep 10 s
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(5))
      << "Wait with a stale key must return without sleeping";
  EXPECT_FALSE(HasWaiters(event_count)) << "Wait must withdraw the waiter";
}

TEST(EventCountTest, CancelWaitWithdrawsTheWaiter) {
  EventCount event_count;
  const EventCount::Key first = event_count.PrepareWait();
  const EventCount::Key second = event_count.PrepareWait();
  event_count.CancelWait(second);
  EXPECT_TRUE(HasWaiters(event_count)) << "the first waiter is still announced";
  event_count.CancelWait(first);  // HasWaiters' notify took its announcement: nothing
  EXPECT_FALSE(HasWaiters(event_count));
  // Both withdrawn before any notify: nobody is seen.
  const EventCount::Key third = event_count.PrepareWait();
  const EventCount::Key fourth = event_count.PrepareWait();
  event_count.CancelWait(fourth);
  event_count.CancelWait(third);
  EXPECT_FALSE(HasWaiters(event_count));
}

// A notify takes the announcements of its epoch with it: of many notifiers after one
// PrepareWait only the first wakes (the epoch moves once), while the waiter has not run
// yet; a waiter withdrawing with the old key after that changes nothing, and a waiter
// announced in the new epoch is seen again.
TEST(EventCountTest, ANotifyTakesTheAnnouncementsWithIt) {
  EventCount event_count;
  const EventCount::Key key = event_count.PrepareWait();
  for (int i = 0; i < 10; ++i) event_count.NotifyIfWaiting();
  const EventCount::Key probe = event_count.PrepareWait();
  EXPECT_EQ(probe, key + 1) << "ten notifies after one PrepareWait must end one epoch";
  event_count.CancelWait(probe);
  const Clock::time_point start = Clock::now();
  event_count.Wait(key, /*timeout_ns=*/10'000'000'000);  // stale key: returns at once
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(5));
  event_count.CancelWait(key);  // a second withdrawal with the old key: nothing
  EXPECT_FALSE(HasWaiters(event_count));
  const EventCount::Key next = event_count.PrepareWait();
  EXPECT_TRUE(HasWaiters(event_count));
  event_count.CancelWait(next);
}

TEST(EventCountTest, WaitTimesOutWhenNobodyNotifies) {
  EventCount event_count;
  for (const std::int64_t timeout_ns :
       {std::int64_t{0}, std::int64_t{1'000'000}, std::int64_t{30'000'000},
        std::int64_t{120'000'000}, std::int64_t{1'100'000'000}}) {
    SCOPED_TRACE(::testing::Message() << "timeout " << timeout_ns << " ns");
    const EventCount::Key key = event_count.PrepareWait();
    const Clock::time_point start = Clock::now();
    event_count.Wait(key, timeout_ns);  // reaching the next line is the main check
    const nanoseconds elapsed = Clock::now() - start;
    EXPECT_GE(elapsed.count(), timeout_ns / 2);
    EXPECT_FALSE(HasWaiters(event_count)) << "a timed-out Wait must withdraw the waiter";
  }
}

TEST(EventCountTest, ParkedWaiterIsWokenByNotifyIfWaiting) {
  EventCount event_count;
  std::atomic<bool> flag{false};
  WaitStats stats;
  bool woken = false;
  std::thread waiter([&] {
    woken = WaitUntil(
        event_count, [&] { return flag.load(std::memory_order_acquire); }, stats);
  });
  // Wait until the waiter has announced itself. HasWaiters' own notify wakes it once
  // (a spurious wake it must survive); then give it time to park again.
  bool saw_waiter = false;
  const Clock::time_point deadline = Clock::now() + std::chrono::seconds(5);
  while (!saw_waiter && Clock::now() < deadline) {
    std::this_thread::sleep_for(milliseconds(1));
    saw_waiter = HasWaiters(event_count);
  }
  std::this_thread::sleep_for(milliseconds(20));
  flag.store(true, std::memory_order_release);
  event_count.NotifyIfWaiting();
  waiter.join();
  EXPECT_TRUE(saw_waiter);
  EXPECT_TRUE(woken);
  // The flag was false when the waiter announced itself, so it parked at least once.
  EXPECT_GE(stats.parks, 1);
  EXPECT_EQ(stats.slow_wakes, 0);
  EXPECT_FALSE(HasWaiters(event_count));
}

// Two threads bounce a round number through two atomics, each parking on its own
// EventCount between rounds. Any lost wake-up stalls a round until the 2 s timeout.
TEST(EventCountTest, PingPongHasNoLostWakeups) {
  EventCount ping_event;  // the responder parks here
  EventCount pong_event;  // the initiator parks here
  std::atomic<int> ping{-1};
  std::atomic<int> pong{-1};
  WaitStats responder_stats;
  std::thread responder([&] {
    for (int round = 0; round < kPingPongRounds; ++round) {
      if (!WaitUntil(
              ping_event, [&] { return ping.load(std::memory_order_acquire) == round; },
              responder_stats)) {
        break;
      }
      pong.store(round, std::memory_order_release);
      pong_event.NotifyIfWaiting();
    }
  });
  WaitStats initiator_stats;
  int mismatches = 0;
  for (int round = 0; round < kPingPongRounds; ++round) {
    ping.store(round, std::memory_order_release);
    ping_event.NotifyIfWaiting();
    if (!WaitUntil(
            pong_event, [&] { return pong.load(std::memory_order_acquire) >= round; },
            initiator_stats)) {
      ADD_FAILURE() << "round " << round << " never answered";
      break;
    }
    if (pong.load(std::memory_order_acquire) != round) ++mismatches;
  }
  responder.join();
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(pong.load(), kPingPongRounds - 1);
  EXPECT_EQ(responder_stats.slow_wakes, 0) << "lost wake-ups on the ping side";
  EXPECT_EQ(initiator_stats.slow_wakes, 0) << "lost wake-ups on the pong side";
  // Each side waits for the other every round, so both must really have parked.
  EXPECT_GT(responder_stats.parks + initiator_stats.parks, 0);
  EXPECT_FALSE(HasWaiters(ping_event));
  EXPECT_FALSE(HasWaiters(pong_event));
}

// Several threads parked on one EventCount are all woken by one notify.
TEST(EventCountTest, NotifyWakesEveryWaiter) {
  constexpr int kWaiters = 3;
  constexpr int kRounds = 200;
  EventCount event_count;
  std::atomic<int> generation{0};
  std::atomic<int> acks{0};
  std::vector<WaitStats> stats(kWaiters);
  std::vector<std::thread> waiters;
  for (int w = 0; w < kWaiters; ++w) {
    waiters.emplace_back([&, w] {
      for (int g = 1; g <= kRounds; ++g) {
        if (!WaitUntil(
                event_count, [&] { return generation.load(std::memory_order_acquire) >= g; },
                stats[w])) {
          return;
        }
        acks.fetch_add(1, std::memory_order_acq_rel);
      }
    });
  }
  int stalled_rounds = 0;
  for (int g = 1; g <= kRounds; ++g) {
    generation.store(g, std::memory_order_release);
    event_count.NotifyIfWaiting();
    // Wait (politely) for every waiter to acknowledge this generation.
    const Clock::time_point deadline = Clock::now() + std::chrono::seconds(10);
    while (acks.load(std::memory_order_acquire) < g * kWaiters) {
      if (Clock::now() > deadline) {
        ++stalled_rounds;
        break;
      }
      std::this_thread::yield();
    }
  }
  for (std::thread& t : waiters) t.join();
  EXPECT_EQ(stalled_rounds, 0);
  EXPECT_EQ(acks.load(), kRounds * kWaiters);
  for (int w = 0; w < kWaiters; ++w) EXPECT_EQ(stats[w].slow_wakes, 0) << "waiter " << w;
  EXPECT_FALSE(HasWaiters(event_count));
}

// The intended use: a consumer parks on an empty ring, the producer notifies after
// each push. Every item must arrive, in order, and no wake-up may be lost.
TEST(EventCountTest, ConsumerParksOnEmptyRing) {
  SpscRing<std::uint64_t> ring(64);
  EventCount data_event;  // consumer parks here when the ring is empty
  EventCount room_event;  // producer parks here when the ring is full
  WaitStats producer_stats;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kRingItems; ++i) {
      if (!ring.TryPush(i)) {
        if (!WaitUntil(
                room_event, [&] { return ring.HasRoom(); }, producer_stats))
          return;
        ASSERT_TRUE(ring.TryPush(i));
      }
      data_event.NotifyIfWaiting();
      // Bursty producer: sometimes pause so that the consumer drains and parks.
      if (i % 1024 == 0) std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  });
  WaitStats consumer_stats;
  std::uint64_t mismatches = 0;
  for (std::uint64_t i = 0; i < kRingItems; ++i) {
    std::uint64_t v = 0;
    if (!ring.TryPop(v)) {
      if (!WaitUntil(
              data_event, [&] { return ring.HasData(); }, consumer_stats)) {
        ADD_FAILURE() << "item " << i << " never arrived";
        break;
      }
      if (!ring.TryPop(v)) {
        ADD_FAILURE() << "woken with data but the pop failed";
        break;
      }
    }
    if (v != i) ++mismatches;
    room_event.NotifyIfWaiting();
  }
  producer.join();
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(consumer_stats.slow_wakes, 0);
  EXPECT_EQ(producer_stats.slow_wakes, 0);
  EXPECT_GT(consumer_stats.parks, 0) << "the bursty producer should make the consumer park";
}

}  // namespace
}  // namespace vtp
