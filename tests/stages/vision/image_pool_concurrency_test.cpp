// ImagePool under threads: a producer fans frames out to consumer threads through SPSC
// rings (with drop_oldest eviction releasing on the producer's thread), consumers read
// and release on theirs. Every frame's pixels are intact when read, no slot is ever
// handed out twice, and all slots come back. Run it under TSan (VTP_SANITIZE=thread).
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "pipeline/ring_buffer.h"
#include "stages/vision/image_pool.h"

namespace vtp {
namespace {

struct Frame {
  std::uint32_t value = 0;
  PooledImage image;
};

TEST(ImagePoolConcurrency, FanOutToThreadsKeepsPixelsIntactAndReturnsEverySlot) {
  constexpr int kConsumers = 3;
  constexpr int kFrames = 20000;
  auto pool = ImagePool::Create({32, 8, 1}, 8);
  std::vector<std::unique_ptr<SpscRing<Frame>>> rings;
  for (int c = 0; c < kConsumers; ++c) {
    rings.push_back(
        std::make_unique<SpscRing<Frame>>(4, c == 0 ? Eviction::kAllowed : Eviction::kForbidden));
  }
  std::atomic<bool> done{false};
  std::atomic<int> corrupt{0};
  std::atomic<std::uint64_t> received{0};
  std::vector<std::thread> consumers;
  for (int c = 0; c < kConsumers; ++c) {
    consumers.emplace_back([&, c] {
      Frame f;
      while (true) {
        if (rings[static_cast<std::size_t>(c)]->TryPop(f)) {
          const cv::Mat view = f.image.View();
          for (int i = 0; i < static_cast<int>(view.total()); ++i) {
            if (view.data[i] != static_cast<std::uint8_t>(f.value)) {
              corrupt.fetch_add(1);
              break;
            }
          }
          f = Frame();  // release on this thread
          received.fetch_add(1);
        } else if (done.load(std::memory_order_acquire)) {
          if (!rings[static_cast<std::size_t>(c)]->TryPop(f)) break;
          f = Frame();
          received.fetch_add(1);
        } else {
          std::this_thread::yield();
        }
      }
    });
  }
  std::uint64_t sent = 0, dropped = 0;
  for (int i = 0; i < kFrames; ++i) {
    Frame f;
    f.image = pool->Acquire();
    if (f.image.empty()) {
      ++dropped;  // as a source would: count and go on
      std::this_thread::yield();
      continue;
    }
    // A fresh slot is held by nobody else: writing it is safe.
    ASSERT_EQ(f.image.use_count(), 1);
    f.value = static_cast<std::uint32_t>(i);
    f.image.MutableView().setTo(cv::Scalar(static_cast<std::uint8_t>(i)));
    for (int c = 0; c < kConsumers; ++c) {
      Frame copy = f;
      if (c == 0) {
        rings[0]->PushEvictingOldest(std::move(copy));  // evicted frames release here
      } else {
        while (!rings[static_cast<std::size_t>(c)]->TryPush(std::move(copy))) {
          std::this_thread::yield();
        }
      }
    }
    ++sent;
  }
  done.store(true, std::memory_order_release);
  for (std::thread& t : consumers) t.join();
  EXPECT_EQ(corrupt.load(), 0);
  EXPECT_GT(sent, kFrames / 4u);
  EXPECT_EQ(pool->stats().acquired, sent);
  EXPECT_EQ(pool->stats().exhausted, dropped);
  EXPECT_LE(pool->stats().high_water, 8);
  EXPECT_EQ(pool->stats().in_use, 0);
  EXPECT_GE(received.load(), sent * 2);  // consumers 1 and 2 saw every frame
}

TEST(ImagePoolConcurrency, ManyThreadsAcquireAndReleaseWithoutDuplicates) {
  constexpr int kThreads = 4;
  auto pool = ImagePool::Create({4, 4, 1}, 6);
  std::atomic<int> duplicates{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 20000; ++i) {
        PooledImage image = pool->Acquire();
        if (image.empty()) continue;
        // Owner-exclusive stamp: another holder of the same slot would overwrite it.
        image.mutable_data()[0] = static_cast<std::uint8_t>(t);
        image.mutable_data()[1] = static_cast<std::uint8_t>(i);
        PooledImage copy = image;
        if (copy.data()[0] != t || copy.data()[1] != static_cast<std::uint8_t>(i)) duplicates++;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(duplicates.load(), 0);
  EXPECT_EQ(pool->stats().in_use, 0);
  EXPECT_LE(pool->stats().high_water, 6);
}

}  // namespace
}  // namespace vtp
