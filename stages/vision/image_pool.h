#pragma once
/// @file
/// Pooled image buffers: camera frames travel through the rings without an allocation
/// per frame once the pool is made.
///
/// An ImagePool owns N slots of one ImageFormat (width × height × channels bytes,
/// 8-bit grey or BGR), allocated once. Acquire() takes a free slot and returns a
/// PooledImage handle; copying a handle increments the slot's atomic reference count
/// (fan-out copies a message to several rings), and the last handle released returns
/// the slot to a lock-free free list (a tagged Treiber stack, so any thread may
/// release and any thread may acquire). An exhausted pool returns an empty handle and
/// counts it: the source drops that frame, it never allocates on the hot path.
///
/// The pool lives as long as its owner's shared_ptr or any slot in use, whichever is
/// longer, so frames still held in a downstream stage stay valid after the source goes.
///
/// Writing pixels is the producer's business before it emits the handle; consumers
/// read through View(). Nothing enforces that, as nothing enforces it on cv::Mat.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core/mat.hpp>

namespace vtp {

/// The shape of the images of one pool: 8 bits per channel, 1 (grey) or 3 (BGR) channels,
/// rows packed (step = width × channels).
struct ImageFormat {
  int width = 0;
  int height = 0;
  int channels = 1;

  std::size_t step() const { return static_cast<std::size_t>(width) * channels; }
  std::size_t bytes() const { return step() * static_cast<std::size_t>(height); }
  /// CV_8UC1 or CV_8UC3.
  int cv_type() const;
  bool valid() const { return width > 0 && height > 0 && (channels == 1 || channels == 3); }
  std::string ToString() const;  ///< "640x480x1"
  friend bool operator==(const ImageFormat&, const ImageFormat&) = default;
};

class ImagePool;

namespace internal {
struct ImageSlot {
  std::atomic<int> refs{0};
  std::atomic<std::uint32_t> next_free{0};
  std::uint8_t* data = nullptr;
  ImagePool* pool = nullptr;
  std::shared_ptr<ImagePool> keep_alive;  ///< set while the slot is in use
};
}  // namespace internal

/// A reference-counted handle to one pooled image, or empty. Copies share the pixels.
class PooledImage {
 public:
  PooledImage() = default;
  PooledImage(const PooledImage& other) noexcept;
  PooledImage(PooledImage&& other) noexcept : slot_(other.slot_) { other.slot_ = nullptr; }
  PooledImage& operator=(const PooledImage& other) noexcept;
  PooledImage& operator=(PooledImage&& other) noexcept;
  ~PooledImage() { reset(); }

  /// Releases this handle (the slot returns to its pool when it was the last).
  void reset() noexcept;
  bool empty() const { return slot_ == nullptr; }
  explicit operator bool() const { return slot_ != nullptr; }

  /// The format of the pool (all zero when empty).
  const ImageFormat& format() const;
  int width() const { return format().width; }
  int height() const { return format().height; }
  int channels() const { return format().channels; }

  const std::uint8_t* data() const { return slot_ ? slot_->data : nullptr; }
  std::uint8_t* mutable_data() { return slot_ ? slot_->data : nullptr; }

  /// A cv::Mat header over the pixels: no copy, no allocation. Empty Mat when empty.
  /// The Mat does not keep the slot alive: keep the handle while using it.
  cv::Mat View() const;
  /// The same, for the producer filling the image before it emits it.
  cv::Mat MutableView() { return View(); }

  /// Handles sharing this slot (0 when empty), for tests and statistics.
  int use_count() const;

 private:
  friend class ImagePool;
  explicit PooledImage(internal::ImageSlot* slot) : slot_(slot) {}
  internal::ImageSlot* slot_ = nullptr;
};

/// A fixed set of image slots of one format. Create with ImagePool::Create.
class ImagePool : public std::enable_shared_from_this<ImagePool> {
 public:
  struct Stats {
    int capacity = 0;
    int in_use = 0;               ///< slots held by some handle now
    int high_water = 0;           ///< the most slots ever in use at once
    std::uint64_t acquired = 0;   ///< successful Acquire calls
    std::uint64_t exhausted = 0;  ///< Acquire calls that found no free slot
  };

  /// Allocates `slots` images of `format` (the only allocation the pool ever makes).
  /// @throws std::invalid_argument on an invalid format or slots < 1.
  static std::shared_ptr<ImagePool> Create(const ImageFormat& format, int slots);

  ImagePool(const ImagePool&) = delete;
  ImagePool& operator=(const ImagePool&) = delete;
  ~ImagePool();

  /// A free slot with reference count 1, or an empty handle when every slot is in use
  /// (counted in Stats::exhausted). Pixels hold whatever the last user left.
  PooledImage Acquire();

  const ImageFormat& format() const { return format_; }
  int capacity() const { return capacity_; }
  Stats stats() const;

 private:
  friend class PooledImage;
  struct Token {};

 public:
  ImagePool(Token, const ImageFormat& format, int slots);  // use Create

 private:
  static constexpr std::uint32_t kNoSlot = 0xFFFFFFFFu;
  void Release(internal::ImageSlot* slot) noexcept;
  void PushFree(std::uint32_t index) noexcept;
  std::uint32_t PopFree() noexcept;

  ImageFormat format_;
  int capacity_;
  std::unique_ptr<std::uint8_t[]> pixels_;
  std::unique_ptr<internal::ImageSlot[]> slots_;
  /// Free list head: index in the low 32 bits, an ABA tag in the high 32 bits.
  std::atomic<std::uint64_t> free_head_{kNoSlot};
  std::atomic<int> in_use_{0};
  std::atomic<int> high_water_{0};
  std::atomic<std::uint64_t> acquired_{0};
  std::atomic<std::uint64_t> exhausted_{0};
};

}  // namespace vtp
