// ImagePool / PooledImage: reference counting, reuse, exhaustion, views without copies.
#include "stages/vision/image_pool.h"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <vector>

#include "pipeline/edge.h"
#include "stages/vision/camera_frame.h"

namespace vtp {
namespace {

TEST(ImagePool, CopiesShareOneSlotAndTheLastReleaseFreesIt) {
  auto pool = ImagePool::Create({64, 48, 1}, 2);
  PooledImage a = pool->Acquire();
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.use_count(), 1);
  a.mutable_data()[5] = 42;
  PooledImage b = a;  // copy: same pixels
  EXPECT_EQ(a.use_count(), 2);
  EXPECT_EQ(b.data(), a.data());
  EXPECT_EQ(b.data()[5], 42);
  EXPECT_EQ(pool->stats().in_use, 1);
  PooledImage c = std::move(b);
  EXPECT_TRUE(b.empty());  // NOLINT(bugprone-use-after-move): moved-from is empty by contract
  EXPECT_EQ(a.use_count(), 2);
  a.reset();
  EXPECT_EQ(pool->stats().in_use, 1);
  c.reset();
  EXPECT_EQ(pool->stats().in_use, 0);
}

TEST(ImagePool, ExhaustedPoolGivesEmptyHandlesAndCountsThem) {
  auto pool = ImagePool::Create({8, 8, 3}, 3);
  std::vector<PooledImage> held;
  for (int i = 0; i < 3; ++i) held.push_back(pool->Acquire());
  std::set<const std::uint8_t*> distinct;
  for (const PooledImage& h : held) distinct.insert(h.data());
  EXPECT_EQ(distinct.size(), 3u);
  EXPECT_TRUE(pool->Acquire().empty());
  EXPECT_TRUE(pool->Acquire().empty());
  const ImagePool::Stats s = pool->stats();
  EXPECT_EQ(s.exhausted, 2u);
  EXPECT_EQ(s.acquired, 3u);
  EXPECT_EQ(s.high_water, 3);
  held.pop_back();
  EXPECT_FALSE(pool->Acquire().empty());  // a released slot is reused
}

TEST(ImagePool, SlotsAreReusedWithoutNewBuffers) {
  auto pool = ImagePool::Create({32, 32, 1}, 4);
  std::set<const std::uint8_t*> seen;
  for (int i = 0; i < 100; ++i) {
    PooledImage a = pool->Acquire();
    PooledImage b = pool->Acquire();
    seen.insert(a.data());
    seen.insert(b.data());
  }
  EXPECT_LE(seen.size(), 4u);  // only the pool's own buffers, ever
  EXPECT_EQ(pool->stats().high_water, 2);
  EXPECT_EQ(pool->stats().acquired, 200u);
}

TEST(ImagePool, ViewWrapsThePixelsWithoutCopying) {
  auto pool = ImagePool::Create({20, 10, 3}, 1);
  PooledImage image = pool->Acquire();
  cv::Mat view = image.MutableView();
  EXPECT_EQ(view.data, image.data());
  EXPECT_EQ(view.type(), CV_8UC3);
  EXPECT_EQ(view.cols, 20);
  EXPECT_EQ(view.rows, 10);
  EXPECT_EQ(view.step[0], 60u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(view.data) % 64, 0u);
  view.setTo(cv::Scalar(1, 2, 3));
  EXPECT_EQ(image.data()[59], 3);
  EXPECT_TRUE(PooledImage().View().empty());
}

TEST(ImagePool, HandlesKeepThePoolAliveAfterItsOwnerLetsGo) {
  PooledImage survivor;
  {
    auto pool = ImagePool::Create({16, 16, 1}, 2);
    survivor = pool->Acquire();
    survivor.mutable_data()[0] = 7;
  }
  EXPECT_EQ(survivor.data()[0], 7);
  EXPECT_EQ(survivor.width(), 16);
  survivor.reset();  // the pool goes with its last slot (ASan would see a leak otherwise)
}

TEST(ImagePool, FanOutThroughRingsReleasesAfterTheLastConsumer) {
  auto pool = ImagePool::Create({16, 16, 1}, 4);
  Edge<CameraFrame> a("cam.frames->a.frames", 4, Overflow::kBlock);
  Edge<CameraFrame> b("cam.frames->b.frames", 2, Overflow::kDropOldest);
  for (int i = 0; i < 3; ++i) {
    Message<CameraFrame> m;
    m.payload.image = pool->Acquire();
    ASSERT_FALSE(m.payload.image.empty());
    m.payload.index = i;
    a.Push(m);  // copy (fan-out), then move, as OutputPort::Emit does
    b.Push(std::move(m));
  }
  // b evicted frame 0 (drop_oldest, capacity 2), but a still holds it.
  EXPECT_EQ(pool->stats().in_use, 3);
  Message<CameraFrame> out;
  ASSERT_TRUE(a.Pop(out));
  EXPECT_EQ(out.payload.index, 0);
  out = Message<CameraFrame>();
  EXPECT_EQ(pool->stats().in_use, 2);  // frame 0 had no other holder left
  ASSERT_TRUE(b.Pop(out));
  EXPECT_EQ(out.payload.index, 1);
  EXPECT_EQ(out.payload.image.use_count(), 2);  // a still holds frame 1
  while (a.Pop(out)) {
  }
  while (b.Pop(out)) {
  }
  out = Message<CameraFrame>();
  EXPECT_EQ(pool->stats().in_use, 0);
}

TEST(ImagePool, RejectsBadFormats) {
  EXPECT_THROW(ImagePool::Create({0, 10, 1}, 2), std::invalid_argument);
  EXPECT_THROW(ImagePool::Create({10, 10, 2}, 2), std::invalid_argument);
  EXPECT_THROW(ImagePool::Create({10, 10, 1}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace vtp
