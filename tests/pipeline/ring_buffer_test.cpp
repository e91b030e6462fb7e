#include "pipeline/ring_buffer.h"
#include "pipeline/cpu_pause.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#if defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define VTP_RING_TEST_TSAN 1
#endif
#endif
#if defined(__SANITIZE_THREAD__)
#define VTP_RING_TEST_TSAN 1
#endif

namespace vtp {
namespace {

// Under TSan every atomic access is ~10-100x slower, so the stress tests shrink.
#ifdef VTP_RING_TEST_TSAN
constexpr std::uint64_t kStressItems = 400'000;
constexpr std::uint64_t kStringStressItems = 100'000;
constexpr std::uint64_t kEvictionStressItems = 300'000;
#else
constexpr std::uint64_t kStressItems = 2'000'000;
constexpr std::uint64_t kStringStressItems = 500'000;
constexpr std::uint64_t kEvictionStressItems = 1'000'000;
#endif

// Counts every construction and destruction; detects destroying an object twice (or
// one that was never constructed) through a magic word.
class Counted {
 public:
  static inline std::atomic<int> constructed{0};
  static inline std::atomic<int> destroyed{0};
  static inline std::atomic<int> bad_destroys{0};

  static void ResetCounters() {
    constructed = 0;
    destroyed = 0;
    bad_destroys = 0;
  }
  static int Live() { return constructed.load() - destroyed.load(); }

  Counted() : value_(-1) { ++constructed; }
  explicit Counted(int value) : value_(value) { ++constructed; }
  Counted(const Counted& other) : value_(other.value_) { ++constructed; }
  Counted(Counted&& other) noexcept : value_(other.value_) {
    other.value_ = -1;
    ++constructed;
  }
  Counted& operator=(const Counted& other) {
    value_ = other.value_;
    return *this;
  }
  Counted& operator=(Counted&& other) noexcept {
    value_ = other.value_;
    other.value_ = -1;
    return *this;
  }
  ~Counted() {
    if (magic_ != kAlive) ++bad_destroys;
    magic_ = kDead;
    ++destroyed;
  }

  int value() const { return value_; }

 private:
  static constexpr std::uint32_t kAlive = 0xA11CE5ED;
  static constexpr std::uint32_t kDead = 0xDEADDEAD;
  std::uint32_t magic_ = kAlive;
  int value_;
};

class CountedTest : public ::testing::Test {
 protected:
  void SetUp() override { Counted::ResetCounters(); }
  void TearDown() override {
    EXPECT_EQ(Counted::constructed.load(), Counted::destroyed.load());
    EXPECT_EQ(Counted::bad_destroys.load(), 0);
  }
};

// ---- construction ---------------------------------------------------------------------

TEST(SpscRingTest, CapacityMustBeAPowerOfTwo) {
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(3), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(6), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(1000), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(6, Eviction::kAllowed), std::invalid_argument);
  for (std::size_t capacity : {1u, 2u, 4u, 64u, 1024u}) {
    SpscRing<int> ring(capacity);
    EXPECT_EQ(ring.capacity(), capacity);
    EXPECT_EQ(ring.SizeApprox(), 0u);
  }
  EXPECT_EQ(SpscRing<int>(8, Eviction::kAllowed).capacity(), 8u);
}

TEST(SpscRingTest, InvalidCapacityMessageNamesTheValue) {
  try {
    SpscRing<int> ring(6);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find('6'), std::string::npos) << e.what();
  }
}

// ---- basic semantics ------------------------------------------------------------------

TEST(SpscRingTest, EmptyPopFails) {
  SpscRing<int> ring(4);
  int out = 42;
  EXPECT_FALSE(ring.HasData());
  EXPECT_FALSE(ring.TryPop(out));
  EXPECT_EQ(out, 42) << "a failed pop must not touch the output";
  std::array<int, 3> batch{7, 7, 7};
  EXPECT_EQ(ring.TryPopBatch(batch), 0u);
  EXPECT_EQ(batch, (std::array<int, 3>{7, 7, 7}));
  EXPECT_EQ(ring.Front(), nullptr);
}

TEST(SpscRingTest, FullPushFailsAndKeepsOrder) {
  SpscRing<int> ring(4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(ring.HasRoom());
    EXPECT_TRUE(ring.TryPush(i));
    EXPECT_EQ(ring.SizeApprox(), static_cast<std::size_t>(i + 1));
  }
  EXPECT_FALSE(ring.HasRoom());
  EXPECT_FALSE(ring.TryPush(99));
  EXPECT_FALSE(ring.TryEmplace(99));
  EXPECT_EQ(ring.SizeApprox(), 4u);
  EXPECT_TRUE(ring.HasData());
  for (int i = 0; i < 4; ++i) {
    int out = -1;
    ASSERT_TRUE(ring.TryPop(out));
    EXPECT_EQ(out, i);
  }
  int out = -1;
  EXPECT_FALSE(ring.TryPop(out));
  EXPECT_EQ(ring.SizeApprox(), 0u);
  EXPECT_TRUE(ring.HasRoom());
}

TEST(SpscRingTest, HasRoomForCountsFreeSlots) {
  SpscRing<int> ring(8);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(ring.TryPush(i));
  EXPECT_TRUE(ring.HasRoomFor(3));
  EXPECT_FALSE(ring.HasRoomFor(4));
  int out = -1;
  ASSERT_TRUE(ring.TryPop(out));
  EXPECT_EQ(out, 0);
  EXPECT_TRUE(ring.HasRoomFor(4)) << "a pop frees a slot";
  EXPECT_FALSE(ring.HasRoomFor(5));
  EXPECT_EQ(ring.SizeAfterPop(), 4u);
}

TEST(SpscRingTest, FullPushDoesNotMoveTheValue) {
  SpscRing<std::string> strings(2);
  ASSERT_TRUE(strings.TryPush(std::string(40, 'a')));
  ASSERT_TRUE(strings.TryPush(std::string(40, 'b')));
  std::string rejected(40, 'c');  // long enough to live on the heap
  EXPECT_FALSE(strings.TryPush(std::move(rejected)));
  EXPECT_EQ(rejected, std::string(40, 'c'));  // NOLINT(bugprone-use-after-move)
  EXPECT_FALSE(strings.TryEmplace(std::move(rejected)));
  EXPECT_EQ(rejected, std::string(40, 'c'));  // NOLINT(bugprone-use-after-move)

  SpscRing<std::unique_ptr<int>> pointers(1);
  ASSERT_TRUE(pointers.TryPush(std::make_unique<int>(1)));
  auto kept = std::make_unique<int>(2);
  int* const raw = kept.get();
  EXPECT_FALSE(pointers.TryPush(std::move(kept)));
  ASSERT_NE(kept, nullptr);  // NOLINT(bugprone-use-after-move)
  EXPECT_EQ(kept.get(), raw);
  EXPECT_EQ(*kept, 2);
}

TEST(SpscRingTest, CapacityOneRing) {
  SpscRing<int> ring(1);
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(ring.TryPush(i));
    ASSERT_FALSE(ring.TryPush(-1));
    int out = -1;
    ASSERT_TRUE(ring.TryPop(out));
    ASSERT_EQ(out, i);
    ASSERT_FALSE(ring.TryPop(out));
  }
}

TEST(SpscRingTest, WrapAroundOverManyCycles) {
  SpscRing<std::uint64_t> ring(8);
  std::uint64_t next_push = 0;
  std::uint64_t next_pop = 0;
  // Vary the fill level so that head and tail cross the end of the array at every
  // offset; 10000 cycles walk the indices through the array more than 10000 times.
  for (int cycle = 0; cycle < 10'000; ++cycle) {
    const int room = static_cast<int>(ring.capacity() - ring.SizeApprox());
    const int fill = std::min(1 + cycle % 8, room);
    for (int i = 0; i < fill; ++i) ASSERT_TRUE(ring.TryPush(next_push++));
    if (ring.SizeApprox() == ring.capacity()) {
      ASSERT_FALSE(ring.TryPush(std::uint64_t{12345}));
    }
    ASSERT_EQ(ring.SizeApprox(), next_push - next_pop);
    const int drain = fill - (cycle % 3 == 0 ? 0 : 1);
    for (int i = 0; i < drain; ++i) {
      std::uint64_t out = ~0ull;
      ASSERT_TRUE(ring.TryPop(out));
      ASSERT_EQ(out, next_pop++);
    }
    // Leave at most a few elements behind, then drain completely now and then.
    if (cycle % 5 == 4) {
      std::uint64_t out = 0;
      while (ring.TryPop(out)) ASSERT_EQ(out, next_pop++);
    }
    ASSERT_EQ(ring.SizeApprox(), next_push - next_pop);
  }
  std::uint64_t out = 0;
  while (ring.TryPop(out)) ASSERT_EQ(out, next_pop++);
  EXPECT_EQ(next_pop, next_push);
  EXPECT_GT(next_push, 8u * 1000u);
}

TEST(SpscRingTest, BatchPushPartialFill) {
  SpscRing<int> ring(8);
  ASSERT_TRUE(ring.TryPush(100));
  ASSERT_TRUE(ring.TryPush(101));
  std::vector<int> items{0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  EXPECT_EQ(ring.TryPushBatch(items), 6u);  // 2 already in, room for 6
  EXPECT_EQ(ring.SizeApprox(), 8u);
  EXPECT_EQ(ring.TryPushBatch(items), 0u);
  EXPECT_EQ(ring.TryPushBatch(std::span<int>()), 0u);

  std::array<int, 3> out{};
  EXPECT_EQ(ring.TryPopBatch(out), 3u);
  EXPECT_EQ(out, (std::array<int, 3>{100, 101, 0}));
  std::array<int, 16> rest{};
  rest.fill(-1);
  EXPECT_EQ(ring.TryPopBatch(rest), 5u);  // partial: only 5 available
  for (int i = 0; i < 5; ++i) EXPECT_EQ(rest[i], i + 1);
  for (int i = 5; i < 16; ++i) EXPECT_EQ(rest[i], -1) << "slot " << i << " was written";
  EXPECT_EQ(ring.TryPopBatch(rest), 0u);
  EXPECT_EQ(ring.TryPopBatch(std::span<int>()), 0u);
}

TEST(SpscRingTest, BatchPushLeavesUnpushedItemsIntact) {
  SpscRing<std::string> ring(4);
  ASSERT_TRUE(ring.TryPush(std::string(30, 'x')));
  std::vector<std::string> items;
  for (int i = 0; i < 5; ++i) items.push_back(std::string(30, static_cast<char>('a' + i)));
  EXPECT_EQ(ring.TryPushBatch(items), 3u);
  EXPECT_EQ(items[3], std::string(30, 'd'));
  EXPECT_EQ(items[4], std::string(30, 'e'));
  std::array<std::string, 4> out;
  ASSERT_EQ(ring.TryPopBatch(out), 4u);
  EXPECT_EQ(out[0], std::string(30, 'x'));
  EXPECT_EQ(out[1], std::string(30, 'a'));
  EXPECT_EQ(out[2], std::string(30, 'b'));
  EXPECT_EQ(out[3], std::string(30, 'c'));
}

TEST(SpscRingTest, BatchWrapsAroundTheArrayEnd) {
  SpscRing<int> ring(8);
  int next_push = 0;
  int next_pop = 0;
  for (int cycle = 0; cycle < 2000; ++cycle) {
    std::array<int, 5> in{};
    for (int& v : in) v = next_push++;
    const std::size_t pushed = ring.TryPushBatch(in);
    next_push -= static_cast<int>(in.size() - pushed);
    std::array<int, 3> out{};
    const std::size_t popped = ring.TryPopBatch(out);
    for (std::size_t i = 0; i < popped; ++i) ASSERT_EQ(out[i], next_pop++);
    ASSERT_EQ(ring.SizeApprox(), static_cast<std::size_t>(next_push - next_pop));
    ASSERT_LE(ring.SizeApprox(), ring.capacity());
  }
  int out = 0;
  while (ring.TryPop(out)) ASSERT_EQ(out, next_pop++);
  EXPECT_EQ(next_pop, next_push);
}

TEST(SpscRingTest, FrontAndPopFront) {
  SpscRing<std::string> ring(4);
  EXPECT_EQ(ring.Front(), nullptr);
  ASSERT_TRUE(ring.TryPush("first"));
  ASSERT_TRUE(ring.TryPush("second"));
  std::string* front = ring.Front();
  ASSERT_NE(front, nullptr);
  EXPECT_EQ(*front, "first");
  EXPECT_EQ(ring.Front(), front) << "Front must not remove the element";
  EXPECT_EQ(ring.SizeApprox(), 2u);
  *front += "!";  // the consumer may work on the element in place
  EXPECT_EQ(*ring.Front(), "first!");
  ring.PopFront();
  EXPECT_EQ(ring.SizeApprox(), 1u);
  ASSERT_NE(ring.Front(), nullptr);
  EXPECT_EQ(*ring.Front(), "second");
  ring.PopFront();
  EXPECT_EQ(ring.Front(), nullptr);
  EXPECT_FALSE(ring.HasData());
}

TEST(SpscRingTest, FrontPopFrontAcrossWrapAround) {
  SpscRing<int> ring(4);
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(ring.TryPush(i));
    ASSERT_TRUE(ring.TryPush(-i));
    ASSERT_NE(ring.Front(), nullptr);
    EXPECT_EQ(*ring.Front(), i);
    ring.PopFront();
    ASSERT_NE(ring.Front(), nullptr);
    EXPECT_EQ(*ring.Front(), -i);
    ring.PopFront();
    EXPECT_EQ(ring.Front(), nullptr);
  }
}

// ---- non-trivially-copyable payloads --------------------------------------------------

TEST(SpscRingTest, StringPayload) {
  SpscRing<std::string> ring(4);
  for (int round = 0; round < 50; ++round) {
    for (int i = 0; i < 4; ++i) {
      // Mix small-buffer and heap strings.
      ASSERT_TRUE(ring.TryPush(std::string(static_cast<std::size_t>(i * 20), 'a' + i)));
    }
    for (int i = 0; i < 4; ++i) {
      std::string out = "garbage";
      ASSERT_TRUE(ring.TryPop(out));
      EXPECT_EQ(out, std::string(static_cast<std::size_t>(i * 20), 'a' + i));
    }
  }
}

TEST(SpscRingTest, UniquePtrPayload) {
  SpscRing<std::unique_ptr<int>> ring(4);
  auto p = std::make_unique<int>(7);
  int* const raw = p.get();
  ASSERT_TRUE(ring.TryPush(std::move(p)));
  EXPECT_EQ(p, nullptr);  // NOLINT(bugprone-use-after-move): moved into the ring
  ASSERT_TRUE(ring.TryEmplace(new int(8)));
  std::unique_ptr<int> out;
  ASSERT_TRUE(ring.TryPop(out));
  EXPECT_EQ(out.get(), raw);
  EXPECT_EQ(*out, 7);
  ASSERT_TRUE(ring.TryPop(out));
  EXPECT_EQ(*out, 8);
  EXPECT_FALSE(ring.TryPop(out));
  EXPECT_EQ(*out, 8);
  // Left in the ring: freed by the ring's destructor (LeakSanitizer would tell).
  ASSERT_TRUE(ring.TryPush(std::make_unique<int>(9)));
}

TEST_F(CountedTest, EveryElementDestroyedExactlyOnce) {
  {
    SpscRing<Counted> ring(8);
    EXPECT_EQ(Counted::Live(), 0) << "the ring must not construct elements up front";
    for (int i = 0; i < 5; ++i) ASSERT_TRUE(ring.TryEmplace(i));
    EXPECT_EQ(Counted::Live(), 5);
    Counted out;
    ASSERT_TRUE(ring.TryPop(out));
    EXPECT_EQ(out.value(), 0);
    EXPECT_EQ(Counted::Live(), 5);  // 4 in the ring + out
    ASSERT_NE(ring.Front(), nullptr);
    EXPECT_EQ(ring.Front()->value(), 1);
    ring.PopFront();
    EXPECT_EQ(Counted::Live(), 4);
    std::array<Counted, 2> batch_out;
    EXPECT_EQ(Counted::Live(), 6);
    ASSERT_EQ(ring.TryPopBatch(batch_out), 2u);
    EXPECT_EQ(batch_out[0].value(), 2);
    EXPECT_EQ(batch_out[1].value(), 3);
    EXPECT_EQ(Counted::Live(), 4);  // 1 in the ring + out + batch_out
    std::vector<Counted> batch_in;
    for (int i = 10; i < 20; ++i) batch_in.emplace_back(i);
    EXPECT_EQ(ring.TryPushBatch(batch_in), 7u);
    EXPECT_EQ(Counted::Live(), 4 + 10 + 7);
    Counted rejected(99);
    EXPECT_FALSE(ring.TryPush(rejected));
    EXPECT_FALSE(ring.TryPush(std::move(rejected)));
    EXPECT_EQ(rejected.value(), 99);  // NOLINT(bugprone-use-after-move)
    EXPECT_EQ(Counted::Live(), 4 + 10 + 7 + 1);
    // Ring destroyed with 8 elements still inside.
  }
  EXPECT_EQ(Counted::Live(), 0);
}

TEST_F(CountedTest, ElementsLeftInAWrappedRingAreDestroyed) {
  {
    SpscRing<Counted> ring(4);
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(ring.TryEmplace(i));
    Counted out;
    ASSERT_TRUE(ring.TryPop(out));
    ASSERT_TRUE(ring.TryPop(out));
    for (int i = 3; i < 6; ++i) ASSERT_TRUE(ring.TryEmplace(i));  // head wraps
    EXPECT_EQ(ring.SizeApprox(), 4u);
    EXPECT_EQ(Counted::Live(), 5);
  }
  EXPECT_EQ(Counted::Live(), 0);
}

// ---- eviction mode --------------------------------------------------------------------

TEST(SpscRingEvictionTest, PushEvictingOldestOnlyEvictsWhenFull) {
  SpscRing<int> ring(4, Eviction::kAllowed);
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(ring.PushEvictingOldest(int{i}));
  EXPECT_EQ(ring.SizeApprox(), 4u);
  EXPECT_TRUE(ring.PushEvictingOldest(4));  // evicts 0
  EXPECT_EQ(ring.SizeApprox(), 4u);
  EXPECT_TRUE(ring.PushEvictingOldest(5));  // evicts 1
  EXPECT_EQ(ring.SizeApprox(), 4u);
  for (int expected = 2; expected < 6; ++expected) {
    int out = -1;
    ASSERT_TRUE(ring.TryPop(out));
    EXPECT_EQ(out, expected);
  }
  int out = -1;
  EXPECT_FALSE(ring.TryPop(out));
  EXPECT_FALSE(ring.HasData());
  EXPECT_FALSE(ring.PushEvictingOldest(6)) << "room available: nothing to evict";
  ASSERT_TRUE(ring.TryPop(out));
  EXPECT_EQ(out, 6);
}

TEST(SpscRingEvictionTest, OrderPreservedOverManyEvictions) {
  SpscRing<int> ring(8, Eviction::kAllowed);
  int evictions = 0;
  for (int i = 0; i < 1000; ++i) evictions += ring.PushEvictingOldest(int{i}) ? 1 : 0;
  EXPECT_EQ(evictions, 1000 - 8);
  std::array<int, 16> out{};
  ASSERT_EQ(ring.TryPopBatch(out), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(out[i], 992 + i);
}

TEST(SpscRingEvictionTest, MixedPushPopAndEviction) {
  SpscRing<int> ring(4, Eviction::kAllowed);
  // The plain push also works in eviction mode, and still refuses when full.
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(ring.TryPush(i));
  EXPECT_FALSE(ring.TryPush(4));
  EXPECT_TRUE(ring.PushEvictingOldest(4));  // evicts 0
  int out = -1;
  ASSERT_TRUE(ring.TryPop(out));
  EXPECT_EQ(out, 1);
  EXPECT_FALSE(ring.PushEvictingOldest(5));  // room after the pop
  EXPECT_TRUE(ring.PushEvictingOldest(6));   // evicts 2
  std::array<int, 4> batch{};
  ASSERT_EQ(ring.TryPopBatch(batch), 4u);
  EXPECT_EQ(batch, (std::array<int, 4>{3, 4, 5, 6}));
  EXPECT_FALSE(ring.HasData());
  EXPECT_EQ(ring.TryPopBatch(batch), 0u);
}

TEST(SpscRingEvictionTest, CapacityOneEviction) {
  SpscRing<int> ring(1, Eviction::kAllowed);
  EXPECT_FALSE(ring.PushEvictingOldest(0));
  for (int i = 1; i < 50; ++i) EXPECT_TRUE(ring.PushEvictingOldest(int{i}));
  int out = -1;
  ASSERT_TRUE(ring.TryPop(out));
  EXPECT_EQ(out, 49);
  EXPECT_FALSE(ring.TryPop(out));
}

TEST_F(CountedTest, EvictionDestroysTheEvictedElement) {
  {
    SpscRing<Counted> ring(2, Eviction::kAllowed);
    EXPECT_FALSE(ring.PushEvictingOldest(Counted(0)));
    EXPECT_FALSE(ring.PushEvictingOldest(Counted(1)));
    EXPECT_EQ(Counted::Live(), 2);
    EXPECT_TRUE(ring.PushEvictingOldest(Counted(2)));
    EXPECT_EQ(Counted::Live(), 2) << "the evicted element must be destroyed";
    Counted out;
    ASSERT_TRUE(ring.TryPop(out));
    EXPECT_EQ(out.value(), 1);
    EXPECT_FALSE(ring.PushEvictingOldest(Counted(3)));
    EXPECT_TRUE(ring.PushEvictingOldest(Counted(4)));  // evicts 2
    ASSERT_TRUE(ring.TryPop(out));
    EXPECT_EQ(out.value(), 3);
    EXPECT_EQ(Counted::Live(), 2);  // element 4 in the ring, and `out`
  }
  EXPECT_EQ(Counted::Live(), 0);
}

TEST(SpscRingEvictionTest, UniquePtrEvictionFreesThePointee) {
  struct Flagging {
    explicit Flagging(int* deleted) : deleted_(deleted) {}
    ~Flagging() { ++*deleted_; }
    int* deleted_;
  };
  int deleted = 0;
  SpscRing<std::unique_ptr<Flagging>> ring(2, Eviction::kAllowed);
  EXPECT_FALSE(ring.PushEvictingOldest(std::make_unique<Flagging>(&deleted)));
  EXPECT_FALSE(ring.PushEvictingOldest(std::make_unique<Flagging>(&deleted)));
  EXPECT_TRUE(ring.PushEvictingOldest(std::make_unique<Flagging>(&deleted)));
  EXPECT_EQ(deleted, 1);
  std::unique_ptr<Flagging> out;
  ASSERT_TRUE(ring.TryPop(out));
  EXPECT_EQ(deleted, 1);
  out.reset();
  EXPECT_EQ(deleted, 2);
}

using SpscRingDeathTest = ::testing::Test;

TEST_F(SpscRingDeathTest, ModeMisuseIsCaught) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        SpscRing<int> ring(4);
        ring.PushEvictingOldest(1);
      },
      "internal check failed");
  EXPECT_DEATH(
      {
        SpscRing<int> ring(4, Eviction::kAllowed);
        ring.Front();
      },
      "internal check failed");
  EXPECT_DEATH(
      {
        SpscRing<int> ring(4);
        ring.PopFront();
      },
      "internal check failed");
}

// ---- two-thread stress ----------------------------------------------------------------

// Wait step after a failed push or pop: mostly a short pause-spin (the other side is
// usually running on the other core and about to act), and every 16th call a yield, so
// that the test still progresses when the machine is oversubscribed and the other side
// is not running at all. Yielding on every failure makes tiny rings crawl under load.
inline void Backoff() {
  thread_local unsigned calls = 0;
  if ((++calls & 15) == 0) {
    std::this_thread::yield();
    return;
  }
  for (int i = 0; i < 16; ++i) CpuPause();
}

// An eviction-mode producer that never pauses keeps the oldest slot claimed so often
// that the consumer hardly ever wins it. Vary the producer's pace every 64 pushes so that
// the run alternates between "ring mostly full, evictions race pops" and "consumer keeps
// up, pops race plain pushes".
inline void PaceEvictingProducer(std::uint64_t i) {
  if (i % 64 != 0) return;
  const std::uint64_t spins = ((i / 64) % 8) * 64;
  for (std::uint64_t k = 0; k < spins; ++k) CpuPause();
  if (i % 4096 == 0) std::this_thread::yield();
}

TEST(SpscRingStressTest, PlainModeInOrderExactlyOnce) {
  constexpr std::uint64_t kN = kStressItems;
  SpscRing<std::uint64_t> ring(1024);
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN; ++i) {
      while (!ring.TryPush(i)) Backoff();
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t out_of_order = 0;
  while (expected < kN) {
    std::uint64_t v = 0;
    if (!ring.TryPop(v)) {
      Backoff();
      continue;
    }
    if (v != expected) ++out_of_order;
    expected = v + 1;  // resynchronize so that one error does not cascade
  }
  producer.join();
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(expected, kN);
  std::uint64_t extra = 0;
  EXPECT_FALSE(ring.TryPop(extra)) << "unexpected extra item " << extra;
  EXPECT_EQ(ring.SizeApprox(), 0u);
}

TEST(SpscRingStressTest, SmallRingStressWithFrontPopFront) {
  constexpr std::uint64_t kN = kStressItems / 10;
  SpscRing<std::uint64_t> ring(2);  // maximal contention on the indices
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN; ++i) {
      while (!ring.TryPush(i)) Backoff();
    }
  });
  std::uint64_t received = 0;
  std::uint64_t mismatches = 0;
  while (received < kN) {
    const std::uint64_t* front = ring.Front();
    if (front == nullptr) {
      Backoff();
      continue;
    }
    if (*front != received) ++mismatches;
    ring.PopFront();
    ++received;
  }
  producer.join();
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(ring.Front(), nullptr);
}

TEST(SpscRingStressTest, BatchModeInOrderExactlyOnce) {
  constexpr std::uint64_t kN = kStressItems;
  SpscRing<std::uint64_t> ring(256);
  std::thread producer([&] {
    std::array<std::uint64_t, 37> batch{};  // odd size: batches straddle the wrap
    std::uint64_t next = 0;
    std::size_t size = 1;
    while (next < kN) {
      // Vary the batch size 1..37 and also push singles.
      size = size % batch.size() + 1;
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(size, kN - next));
      for (std::size_t i = 0; i < n; ++i) batch[i] = next + i;
      std::size_t done = 0;
      while (done < n) {
        const std::size_t pushed =
            ring.TryPushBatch(std::span<std::uint64_t>(batch).subspan(done, n - done));
        if (pushed == 0) Backoff();
        done += pushed;
      }
      next += n;
      if (next < kN && ring.TryPush(next)) ++next;
    }
  });
  std::array<std::uint64_t, 53> out{};
  std::uint64_t expected = 0;
  std::uint64_t mismatches = 0;
  std::uint64_t oversized = 0;
  std::size_t want = 1;
  while (expected < kN) {
    want = want % out.size() + 1;
    const std::size_t n = ring.TryPopBatch(std::span<std::uint64_t>(out).first(want));
    if (n == 0) {
      Backoff();
      continue;
    }
    if (n > want) ++oversized;
    for (std::size_t i = 0; i < n; ++i) {
      if (out[i] != expected) ++mismatches;
      expected = out[i] + 1;
    }
  }
  producer.join();
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(oversized, 0u);
  EXPECT_EQ(expected, kN);
  std::uint64_t extra = 0;
  EXPECT_FALSE(ring.TryPop(extra));
}

std::string StressString(std::uint64_t i) {
  // Longer than the small-string buffer, so every element owns heap memory.
  return "payload-" + std::to_string(i) + "-" + std::string(i % 24, 'z');
}

TEST(SpscRingStressTest, StringPayloadInOrderExactlyOnce) {
  constexpr std::uint64_t kN = kStringStressItems;
  SpscRing<std::string> ring(128);
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN; ++i) {
      std::string s = StressString(i);
      while (!ring.TryPush(std::move(s))) Backoff();  // a failed push keeps `s`
    }
  });
  std::uint64_t mismatches = 0;
  std::string out;
  for (std::uint64_t i = 0; i < kN; ++i) {
    while (!ring.TryPop(out)) Backoff();
    if (out != StressString(i)) {
      if (++mismatches < 5) ADD_FAILURE() << "item " << i << ": got '" << out << "'";
    }
  }
  producer.join();
  EXPECT_EQ(mismatches, 0u);
  EXPECT_FALSE(ring.TryPop(out));
}

TEST(SpscRingStressTest, StringPayloadBatches) {
  constexpr std::uint64_t kN = kStringStressItems;
  SpscRing<std::string> ring(64);
  std::thread producer([&] {
    std::vector<std::string> batch(13);
    std::uint64_t next = 0;
    while (next < kN) {
      const std::size_t n =
          static_cast<std::size_t>(std::min<std::uint64_t>(batch.size(), kN - next));
      for (std::size_t i = 0; i < n; ++i) batch[i] = StressString(next + i);
      std::size_t done = 0;
      while (done < n) {
        const std::size_t pushed =
            ring.TryPushBatch(std::span<std::string>(batch).subspan(done, n - done));
        if (pushed == 0) Backoff();
        done += pushed;
      }
      next += n;
    }
  });
  std::vector<std::string> out(7);
  std::uint64_t expected = 0;
  std::uint64_t mismatches = 0;
  while (expected < kN) {
    const std::size_t n = ring.TryPopBatch(out);
    if (n == 0) {
      Backoff();
      continue;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (out[i] != StressString(expected)) ++mismatches;
      ++expected;
    }
  }
  producer.join();
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(expected, kN);
}

// Eviction stress: the producer never blocks. Every pushed value must end up either
// consumed (exactly once, in increasing order) or evicted (exactly once), never both.
// FateTracked records which: the consumer marks what it consumed and Release()s it;
// a destructor that runs on an element still owning its value must be an eviction.
class FateTracked {
 public:
  FateTracked() = default;
  FateTracked(std::uint64_t value, std::vector<std::uint8_t>* evicted)
      : value_(value), evicted_(evicted) {}
  FateTracked(FateTracked&& other) noexcept
      : value_(other.value_), evicted_(std::exchange(other.evicted_, nullptr)) {}
  FateTracked& operator=(FateTracked&& other) noexcept {
    if (evicted_ != nullptr) ++(*evicted_)[value_];  // overwriting a live value: lost
    value_ = other.value_;
    evicted_ = std::exchange(other.evicted_, nullptr);
    return *this;
  }
  FateTracked(const FateTracked&) = delete;
  FateTracked& operator=(const FateTracked&) = delete;
  ~FateTracked() {
    if (evicted_ != nullptr) ++(*evicted_)[value_];
  }

  bool owns() const { return evicted_ != nullptr; }
  std::uint64_t value() const { return value_; }
  void Release() { evicted_ = nullptr; }

 private:
  std::uint64_t value_ = 0;
  std::vector<std::uint8_t>* evicted_ = nullptr;
};

void RunEvictionStress(std::size_t capacity, bool batch_consumer) {
  const std::uint64_t kN = kEvictionStressItems;
  SCOPED_TRACE(::testing::Message() << "capacity " << capacity << ", batch " << batch_consumer);
  // Written only by the producer thread (evictions run there), read after join.
  std::vector<std::uint8_t> evicted(kN, 0);
  std::vector<std::uint8_t> consumed(kN, 0);
  std::atomic<bool> done{false};
  std::uint64_t evictions_reported = 0;
  {
    SpscRing<FateTracked> ring(capacity, Eviction::kAllowed);
    std::thread producer([&] {
      for (std::uint64_t i = 0; i < kN; ++i) {
        if (ring.PushEvictingOldest(FateTracked(i, &evicted))) ++evictions_reported;
        PaceEvictingProducer(i);
      }
      done.store(true, std::memory_order_release);
    });

    std::uint64_t pops = 0;
    std::uint64_t non_increasing = 0;
    std::uint64_t not_owned = 0;
    bool have_last = false;
    std::uint64_t last = 0;
    auto consume = [&](FateTracked& item) {
      if (!item.owns()) {
        ++not_owned;
        return;
      }
      const std::uint64_t v = item.value();
      if (have_last && v <= last) ++non_increasing;
      have_last = true;
      last = v;
      if (v < kN) ++consumed[v];
      item.Release();
      ++pops;
    };
    std::array<FateTracked, 5> batch;
    FateTracked single;
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);
      std::size_t n = 0;
      if (batch_consumer) {
        n = ring.TryPopBatch(batch);
        for (std::size_t i = 0; i < n; ++i) consume(batch[i]);
      } else if (ring.TryPop(single)) {
        n = 1;
        consume(single);
      }
      if (n == 0) {
        if (finished) break;  // the producer was done before this empty pop
        Backoff();
      }
    }
    producer.join();
    EXPECT_FALSE(ring.HasData());
    EXPECT_EQ(non_increasing, 0u);
    EXPECT_EQ(not_owned, 0u);
    EXPECT_GT(pops, 0u);
    EXPECT_TRUE(have_last && last == kN - 1) << "the last value can never be evicted";
    EXPECT_EQ(pops + evictions_reported, kN);
    ::testing::Test::RecordProperty("pops", static_cast<int>(pops));
    ::testing::Test::RecordProperty("evictions", static_cast<int>(evictions_reported));
  }

  std::uint64_t total_evicted = 0;
  std::uint64_t twice = 0;
  std::uint64_t lost = 0;
  std::uint64_t both = 0;
  for (std::uint64_t v = 0; v < kN; ++v) {
    total_evicted += evicted[v];
    if (consumed[v] > 1 || evicted[v] > 1) ++twice;
    if (consumed[v] + evicted[v] == 0) ++lost;
    if (consumed[v] != 0 && evicted[v] != 0) ++both;
  }
  EXPECT_EQ(twice, 0u) << "values consumed or evicted more than once";
  EXPECT_EQ(lost, 0u) << "values neither consumed nor evicted";
  EXPECT_EQ(both, 0u) << "values both consumed and evicted";
  EXPECT_EQ(total_evicted, evictions_reported)
      << "PushEvictingOldest's return value must match the elements it destroyed";
}

TEST(SpscRingStressTest, EvictionModeSmallRing) { RunEvictionStress(4, false); }
TEST(SpscRingStressTest, EvictionModeCapacityOne) { RunEvictionStress(1, false); }
TEST(SpscRingStressTest, EvictionModeLargerRingBatchConsumer) { RunEvictionStress(64, true); }

TEST(SpscRingStressTest, EvictionModeUint64) {
  const std::uint64_t kN = kEvictionStressItems;
  SpscRing<std::uint64_t> ring(8, Eviction::kAllowed);
  std::atomic<bool> done{false};
  std::uint64_t evicted = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN; ++i) {
      if (ring.PushEvictingOldest(std::uint64_t{i})) ++evicted;
      PaceEvictingProducer(i);
    }
    done.store(true, std::memory_order_release);
  });
  std::vector<std::uint8_t> seen(kN, 0);
  std::uint64_t consumed = 0;
  std::uint64_t non_increasing = 0;
  std::uint64_t duplicates = 0;
  std::uint64_t out_of_range = 0;
  std::uint64_t last = 0;
  for (;;) {
    const bool finished = done.load(std::memory_order_acquire);
    std::uint64_t v = 0;
    if (!ring.TryPop(v)) {
      if (finished) break;
      Backoff();
      continue;
    }
    if (v >= kN) {
      ++out_of_range;
      continue;
    }
    if (consumed != 0 && v <= last) ++non_increasing;
    if (seen[v]++ != 0) ++duplicates;
    last = v;
    ++consumed;
  }
  producer.join();
  EXPECT_EQ(out_of_range, 0u);
  EXPECT_EQ(non_increasing, 0u);
  EXPECT_EQ(duplicates, 0u);
  EXPECT_EQ(consumed + evicted, kN);
  EXPECT_EQ(last, kN - 1);
}

TEST_F(CountedTest, EvictionStressConstructionsMatchDestructions) {
  const int kN = static_cast<int>(kEvictionStressItems / 4);
  std::atomic<bool> done{false};
  {
    SpscRing<Counted> ring(4, Eviction::kAllowed);
    std::thread producer([&] {
      for (int i = 0; i < kN; ++i) {
        ring.PushEvictingOldest(Counted(i));
        PaceEvictingProducer(static_cast<std::uint64_t>(i));
      }
      done.store(true, std::memory_order_release);
    });
    Counted out;
    int last = -1;
    int non_increasing = 0;
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);
      if (ring.TryPop(out)) {
        if (out.value() <= last) ++non_increasing;
        last = out.value();
      } else if (finished) {
        break;
      } else {
        Backoff();
      }
    }
    producer.join();
    EXPECT_EQ(non_increasing, 0);
    EXPECT_EQ(last, kN - 1);
    EXPECT_EQ(Counted::Live(), 1);  // only `out`
  }
  EXPECT_EQ(Counted::Live(), 0);
}

}  // namespace
}  // namespace vtp
