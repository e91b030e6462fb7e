// SpscRing's batch path for every way it copies items: small trivially copyable items a
// cache line at a time (1, 4, 8 and 16 bytes), trivially copyable items that do not
// divide a line (24 bytes, item by item), large ones as bytes (1 KiB) and non-trivial
// ones (std::string) by move. Every start position, fill level and batch size of small
// rings, so that every batch meets the wrap-around, partial batches and full and empty
// rings.

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "pipeline/cpu_pause.h"
#include "pipeline/ring_buffer.h"

namespace vtp {
namespace {

struct Item16 {
  std::uint64_t seq = 0;
  std::uint64_t check = 0;
};
struct Item24 {
  std::uint64_t seq = 0;
  std::uint64_t check = 0;
  std::uint64_t more = 0;
};
struct Item1KiB {
  std::uint64_t seq = 0;
  std::array<std::uint64_t, 127> payload{};
};

// Every item carries its sequence number, and each field a value derived from it, so
// that a torn, shifted or stale copy is seen.
template <class T>
T Make(std::uint64_t seq) {
  if constexpr (std::is_same_v<T, std::string>) {
    return "item-" + std::to_string(seq) + std::string(seq % 20, 'x');  // some on the heap
  } else if constexpr (std::is_integral_v<T>) {
    return static_cast<T>(seq * 2654435761u + 7);
  } else if constexpr (std::is_same_v<T, Item1KiB>) {
    T item;
    item.seq = seq;
    for (std::size_t i = 0; i < item.payload.size(); ++i) item.payload[i] = seq * 131 + i;
    return item;
  } else if constexpr (std::is_same_v<T, Item24>) {
    return T{seq, ~seq, seq * 3};
  } else {
    return T{seq, ~seq};
  }
}

template <class T>
bool Same(const T& a, const T& b) {
  if constexpr (std::is_same_v<T, Item1KiB>) {
    return a.seq == b.seq && a.payload == b.payload;
  } else if constexpr (std::is_same_v<T, Item24>) {
    return a.seq == b.seq && a.check == b.check && a.more == b.more;
  } else if constexpr (std::is_same_v<T, Item16>) {
    return a.seq == b.seq && a.check == b.check;
  } else {
    return a == b;
  }
}

template <class T>
class RingBatchTest : public ::testing::Test {};

using ItemTypes = ::testing::Types<std::uint8_t, std::uint32_t, std::uint64_t, Item16, Item24,
                                   Item1KiB, std::string>;
TYPED_TEST_SUITE(RingBatchTest, ItemTypes);

// From every start index and fill level, a batch of every size up to beyond the
// capacity: the ring takes exactly what fits, the rest of the batch is left for the
// caller, and batch pops of every size give the items back in order, then nothing.
TYPED_TEST(RingBatchTest, EveryStartFillAndBatchSize) {
  using T = TypeParam;
  // The largest ring holds four cache lines of items at least, so that batches of
  // several whole lines, and lines split by the wrap, occur.
  const std::size_t lines_ring = std::max<std::size_t>(32, std::bit_ceil(256 / sizeof(T)));
  for (const std::size_t capacity : {std::size_t{1}, std::size_t{8}, std::size_t{16}, lines_ring}) {
    // Every value in small rings; in the large one a step that is no power of two, so that
    // starts, fills and sizes fall on and off the line boundaries.
    const std::size_t step = capacity <= 16 ? 1 : capacity / 16 + 1;
    for (std::size_t start = 0; start < capacity; start += step) {
      for (std::size_t fill = 0; fill <= capacity; fill += step) {
        for (std::size_t batch = 0; batch <= capacity + 3; batch += step) {
          SpscRing<T> ring(capacity);
          T scratch{};
          for (std::size_t i = 0; i < start; ++i) {  // moves both indices to `start`
            ASSERT_TRUE(ring.TryPush(Make<T>(999)));
            ASSERT_TRUE(ring.TryPop(scratch));
          }
          std::uint64_t next = 0;
          for (std::size_t i = 0; i < fill; ++i) ASSERT_TRUE(ring.TryPush(Make<T>(next++)));
          std::vector<T> items;
          for (std::size_t i = 0; i < batch; ++i) items.push_back(Make<T>(next + i));
          const std::size_t pushed = ring.TryPushBatch(std::span<T>(items));
          ASSERT_EQ(pushed, std::min(batch, capacity - fill))
              << "capacity " << capacity << " start " << start << " fill " << fill;
          for (std::size_t i = pushed; i < batch; ++i) {
            ASSERT_TRUE(Same(items[i], Make<T>(next + i))) << "an unpushed item was touched";
          }
          next += pushed;
          EXPECT_EQ(ring.HasRoom(), fill + pushed < capacity);

          // Pop in batches of 1, 2, 3, ... (the last one partial), checking every item.
          std::uint64_t expected = 0;
          std::vector<T> out(capacity + 2);
          for (std::size_t want = 1; expected < next; ++want) {
            const std::size_t n =
                ring.TryPopBatch(std::span<T>(out).first(std::min(want, out.size())));
            ASSERT_EQ(n, std::min<std::size_t>(std::min(want, out.size()), next - expected));
            for (std::size_t i = 0; i < n; ++i) {
              ASSERT_TRUE(Same(out[i], Make<T>(expected + i)))
                  << "item " << expected + i << ", capacity " << capacity << " start " << start
                  << " fill " << fill << " batch " << batch;
            }
            expected += n;
          }
          EXPECT_EQ(ring.TryPopBatch(std::span<T>(out)), 0u);
          EXPECT_FALSE(ring.HasData());
        }
      }
    }
  }
}

// The slot array starts on a 128-byte boundary, so batches of whole cache lines of items
// cover whole lines.
TYPED_TEST(RingBatchTest, SlotsStartOnAnIndexBlockBoundary) {
  using T = TypeParam;
  for (int i = 0; i < 16; ++i) {
    SpscRing<T> ring(8);
    ASSERT_TRUE(ring.TryPush(Make<T>(1)));
    const auto address = reinterpret_cast<std::uintptr_t>(ring.Front());
    EXPECT_EQ(address % kIndexBlockBytes, 0u);
  }
}

// Two threads, batches of changing size through a small ring: every 16-byte item
// arrives once, in order and whole (the line copies race with nothing).
TEST(RingBatchStressTest, LineCopiedItemsArriveWholeAndInOrder) {
  constexpr std::uint64_t kItems = 300'000;
  SpscRing<Item16> ring(64);
  std::thread producer([&] {
    std::array<Item16, 29> batch{};
    std::uint64_t next = 0;
    std::size_t size = 0;
    while (next < kItems) {
      size = size % batch.size() + 1;
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(size, kItems - next));
      for (std::size_t i = 0; i < n; ++i) batch[i] = Make<Item16>(next + i);
      std::size_t done = 0;
      while (done < n) {
        const std::size_t pushed =
            ring.TryPushBatch(std::span<Item16>(batch).subspan(done, n - done));
        if (pushed == 0) CpuPause();
        done += pushed;
      }
      next += n;
    }
  });
  std::array<Item16, 23> out{};
  std::uint64_t expected = 0;
  std::uint64_t bad = 0;
  std::size_t want = 0;
  while (expected < kItems) {
    want = want % out.size() + 1;
    const std::size_t n = ring.TryPopBatch(std::span<Item16>(out).first(want));
    if (n == 0) {
      CpuPause();
      continue;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!Same(out[i], Make<Item16>(expected))) ++bad;
      ++expected;
    }
  }
  producer.join();
  EXPECT_EQ(bad, 0u);
  EXPECT_FALSE(ring.HasData());
}

}  // namespace
}  // namespace vtp
