#include "stages/vision/image_pool.h"

#include <stdexcept>

#include "pipeline/check.h"

namespace vtp {

namespace {
constexpr std::size_t kAlignBytes = 64;
constexpr std::size_t RoundUp(std::size_t n) {
  return (n + kAlignBytes - 1) / kAlignBytes * kAlignBytes;
}
const ImageFormat kEmptyFormat{0, 0, 0};
}  // namespace

int ImageFormat::cv_type() const { return CV_8UC(channels); }

std::string ImageFormat::ToString() const {
  return std::to_string(width) + "x" + std::to_string(height) + "x" + std::to_string(channels);
}

// ---- PooledImage ----------------------------------------------------------------------

PooledImage::PooledImage(const PooledImage& other) noexcept : slot_(other.slot_) {
  if (slot_) slot_->refs.fetch_add(1, std::memory_order_relaxed);
}

PooledImage& PooledImage::operator=(const PooledImage& other) noexcept {
  if (this != &other) {
    if (other.slot_) other.slot_->refs.fetch_add(1, std::memory_order_relaxed);
    reset();
    slot_ = other.slot_;
  }
  return *this;
}

PooledImage& PooledImage::operator=(PooledImage&& other) noexcept {
  if (this != &other) {
    reset();
    slot_ = other.slot_;
    other.slot_ = nullptr;
  }
  return *this;
}

void PooledImage::reset() noexcept {
  internal::ImageSlot* slot = slot_;
  slot_ = nullptr;
  // acq_rel: the last releaser sees every other holder's reads of the pixels finished.
  if (slot && slot->refs.fetch_sub(1, std::memory_order_acq_rel) == 1) slot->pool->Release(slot);
}

const ImageFormat& PooledImage::format() const {
  return slot_ ? slot_->pool->format() : kEmptyFormat;
}

cv::Mat PooledImage::View() const {
  if (!slot_) return cv::Mat();
  const ImageFormat& f = slot_->pool->format();
  return cv::Mat(f.height, f.width, f.cv_type(), slot_->data, f.step());
}

int PooledImage::use_count() const {
  return slot_ ? slot_->refs.load(std::memory_order_relaxed) : 0;
}

// ---- ImagePool ------------------------------------------------------------------------

std::shared_ptr<ImagePool> ImagePool::Create(const ImageFormat& format, int slots) {
  if (!format.valid()) {
    throw std::invalid_argument("ImagePool: invalid image format " + format.ToString() +
                                " (width and height > 0, 1 or 3 channels)");
  }
  if (slots < 1 || slots > 4096) {
    throw std::invalid_argument("ImagePool: slots = " + std::to_string(slots) +
                                ": must be 1..4096");
  }
  return std::make_shared<ImagePool>(Token{}, format, slots);
}

ImagePool::ImagePool(Token, const ImageFormat& format, int slots)
    : format_(format), capacity_(slots) {
  const std::size_t stride = RoundUp(format.bytes());
  pixels_.reset(new std::uint8_t[stride * static_cast<std::size_t>(slots) + kAlignBytes]());
  const auto base = reinterpret_cast<std::uintptr_t>(pixels_.get());
  std::uint8_t* aligned = pixels_.get() + (RoundUp(base) - base);
  slots_.reset(new internal::ImageSlot[static_cast<std::size_t>(slots)]);
  for (int i = slots - 1; i >= 0; --i) {
    internal::ImageSlot& s = slots_[static_cast<std::size_t>(i)];
    s.data = aligned + stride * static_cast<std::size_t>(i);
    s.pool = this;
    PushFree(static_cast<std::uint32_t>(i));
  }
}

ImagePool::~ImagePool() {
  // Every slot in use holds a shared_ptr to the pool, so none can be in use here.
  VTP_CHECK(in_use_.load(std::memory_order_acquire) == 0);
}

void ImagePool::PushFree(std::uint32_t index) noexcept {
  std::uint64_t old_head = free_head_.load(std::memory_order_relaxed);
  std::uint64_t new_head;
  do {
    slots_[index].next_free.store(static_cast<std::uint32_t>(old_head), std::memory_order_relaxed);
    new_head = (((old_head >> 32) + 1) << 32) | index;
  } while (!free_head_.compare_exchange_weak(old_head, new_head, std::memory_order_release,
                                             std::memory_order_relaxed));
}

std::uint32_t ImagePool::PopFree() noexcept {
  std::uint64_t old_head = free_head_.load(std::memory_order_acquire);
  while (true) {
    const auto index = static_cast<std::uint32_t>(old_head);
    if (index == kNoSlot) return kNoSlot;
    // The slot may be taken and pushed again meanwhile; the tag makes the CAS fail then.
    const std::uint32_t next = slots_[index].next_free.load(std::memory_order_relaxed);
    const std::uint64_t new_head = (((old_head >> 32) + 1) << 32) | next;
    if (free_head_.compare_exchange_weak(old_head, new_head, std::memory_order_acquire,
                                         std::memory_order_acquire)) {
      return index;
    }
  }
}

PooledImage ImagePool::Acquire() {
  const std::uint32_t index = PopFree();
  if (index == kNoSlot) {
    exhausted_.fetch_add(1, std::memory_order_relaxed);
    return PooledImage();
  }
  internal::ImageSlot& slot = slots_[index];
  slot.keep_alive = shared_from_this();  // a reference count increment, no allocation
  slot.refs.store(1, std::memory_order_relaxed);
  acquired_.fetch_add(1, std::memory_order_relaxed);
  const int now = in_use_.fetch_add(1, std::memory_order_relaxed) + 1;
  int high = high_water_.load(std::memory_order_relaxed);
  while (now > high && !high_water_.compare_exchange_weak(high, now, std::memory_order_relaxed)) {
  }
  return PooledImage(&slot);
}

void ImagePool::Release(internal::ImageSlot* slot) noexcept {
  // Take the pool's keep-alive before the slot is free: once pushed, another thread may
  // acquire the slot and set it. Dropping it last may destroy the pool, so touch
  // nothing of `this` afterwards.
  std::shared_ptr<ImagePool> keep_alive = std::move(slot->keep_alive);
  in_use_.fetch_sub(1, std::memory_order_release);
  PushFree(static_cast<std::uint32_t>(slot - slots_.get()));
}

ImagePool::Stats ImagePool::stats() const {
  Stats s;
  s.capacity = capacity_;
  s.in_use = in_use_.load(std::memory_order_acquire);
  s.high_water = high_water_.load(std::memory_order_relaxed);
  s.acquired = acquired_.load(std::memory_order_relaxed);
  s.exhausted = exhausted_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace vtp
