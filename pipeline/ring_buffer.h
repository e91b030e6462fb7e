#pragma once
/// @file
/// Single-producer/single-consumer lock-free ring, the edge of every graph.
///
/// Capacity is a power of two. The producer's index and the consumer's index live on
/// separate 128-byte blocks (two cache lines: adjacent-line prefetch would otherwise
/// couple them), and each side keeps a cached copy of the other's index so that the
/// common case touches no shared line at all. Elements are constructed in place on push
/// and destroyed on pop, so non-trivially-copyable payloads are fine; nothing allocates
/// after construction.
///
/// Eviction mode (for the `drop_oldest` overflow policy) lets the producer remove the
/// oldest element when the ring is full. Then both sides may advance the tail, so each
/// slot carries a claim flag: whoever removes element t first claims slot t and checks
/// the tail is still t. The plain mode pays nothing for it.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "pipeline/check.h"
#include "pipeline/cpu_pause.h"

namespace vtp {

inline constexpr std::size_t kIndexBlockBytes = 128;

/// True for 1, 2, 4, 8, ...
constexpr bool IsPowerOfTwo(std::size_t n) { return n != 0 && (n & (n - 1)) == 0; }

/// Whether the producer may evict the oldest element of a full ring.
enum class Eviction { kForbidden, kAllowed };

/// The indices of an SpscRing, apart from its element type: what the readiness checks of
/// the executor and the edges need, without a virtual call.
class SpscRingIndices {
 public:
  SpscRingIndices(const SpscRingIndices&) = delete;
  SpscRingIndices& operator=(const SpscRingIndices&) = delete;

  std::size_t capacity() const { return mask_ + 1; }

  /// Elements in the ring as seen from either side; exact only when both are quiet.
  std::size_t SizeApprox() const {
    const std::size_t tail = consumer_.tail.load(std::memory_order_acquire);
    const std::size_t head = producer_.head.load(std::memory_order_acquire);
    return head - tail;
  }

  /// True when the consumer would find an element (consumer side).
  bool HasData() {
    if (evicting_) {
      return consumer_.tail.load(std::memory_order_acquire) !=
             producer_.head.load(std::memory_order_acquire);
    }
    return HasDataAt(consumer_.tail.load(std::memory_order_relaxed));
  }

  /// True when the producer could push now (producer side).
  bool HasRoom() { return HasRoomAt(producer_.head.load(std::memory_order_relaxed)); }

  /// True when the producer could push `count` (at most the capacity) now (producer side).
  bool HasRoomFor(std::size_t count) {
    const std::size_t head = producer_.head.load(std::memory_order_relaxed);
    if (head - producer_.cached_tail + count <= capacity()) return true;
    producer_.cached_tail = consumer_.tail.load(std::memory_order_acquire);
    return head - producer_.cached_tail + count <= capacity();
  }

  /// Consumer side, after a pop: the exact number of elements left (reads the
  /// producer's index).
  std::size_t SizeAfterPop() {
    consumer_.cached_head = producer_.head.load(std::memory_order_acquire);
    return consumer_.cached_head - consumer_.tail.load(std::memory_order_relaxed);
  }

 protected:
  SpscRingIndices(std::size_t capacity, bool evicting)
      : mask_(CheckedCapacity(capacity) - 1), evicting_(evicting) {}
  ~SpscRingIndices() = default;

  static std::size_t CheckedCapacity(std::size_t capacity) {
    if (!IsPowerOfTwo(capacity)) {
      throw std::invalid_argument("SpscRing capacity must be a power of two, got " +
                                  std::to_string(capacity));
    }
    return capacity;
  }

  bool HasRoomAt(std::size_t head) {
    if (head - producer_.cached_tail <= mask_) return true;
    producer_.cached_tail = consumer_.tail.load(std::memory_order_acquire);
    return head - producer_.cached_tail <= mask_;
  }
  bool HasDataAt(std::size_t tail) {
    if (consumer_.cached_head != tail) return true;
    consumer_.cached_head = producer_.head.load(std::memory_order_acquire);
    return consumer_.cached_head != tail;
  }

  struct alignas(kIndexBlockBytes) ProducerBlock {
    std::atomic<std::size_t> head{0};
    std::size_t cached_tail = 0;
  };
  struct alignas(kIndexBlockBytes) ConsumerBlock {
    std::atomic<std::size_t> tail{0};
    std::size_t cached_head = 0;
  };

  const std::size_t mask_;
  const bool evicting_;
  ProducerBlock producer_;
  ConsumerBlock consumer_;
};

template <class T>
class SpscRing : public SpscRingIndices {
 public:
  /// @throws std::invalid_argument unless `capacity` is a power of two >= 1.
  explicit SpscRing(std::size_t capacity, Eviction eviction = Eviction::kForbidden)
      : SpscRingIndices(capacity, eviction == Eviction::kAllowed),
        slots_(static_cast<Slot*>(
            ::operator new[](capacity * sizeof(Slot), std::align_val_t{kSlotsAlign}))),
        claims_(eviction == Eviction::kAllowed ? new std::atomic<std::uint8_t>[capacity]
                                               : nullptr) {
    if (claims_) {
      for (std::size_t i = 0; i < capacity; ++i) claims_[i].store(0, std::memory_order_relaxed);
    }
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;
  ~SpscRing() {
    const std::size_t head = producer_.head.load(std::memory_order_acquire);
    for (std::size_t t = consumer_.tail.load(std::memory_order_acquire); t != head; ++t) {
      Destroy(t);
    }
  }

  // ---- producer side -----------------------------------------------------------------

  /// Producer side: the exact size when it may exceed `floor`, else some value <= floor.
  /// The consumer's index is read only when the cached one cannot rule that out, so
  /// tracking a high-water mark costs a shared read about once per `floor` pushes.
  std::size_t SizeIfAbove(std::size_t floor) {
    const std::size_t head = producer_.head.load(std::memory_order_relaxed);
    if (head - producer_.cached_tail <= floor) return head - producer_.cached_tail;
    producer_.cached_tail = consumer_.tail.load(std::memory_order_acquire);
    return head - producer_.cached_tail;
  }

  /// Constructs an element in place; false (and nothing constructed) when full.
  template <class... Args>
  bool TryEmplace(Args&&... args) {
    const std::size_t head = producer_.head.load(std::memory_order_relaxed);
    if (!HasRoomAt(head)) return false;
    ::new (Address(head)) T(std::forward<Args>(args)...);
    producer_.head.store(head + 1, std::memory_order_release);
    return true;
  }
  bool TryPush(T&& value) { return TryEmplace(std::move(value)); }
  bool TryPush(const T& value) { return TryEmplace(value); }

  /// Moves as many of `items` as fit, in order; returns how many were pushed.
  std::size_t TryPushBatch(std::span<T> items) {
    const std::size_t head = producer_.head.load(std::memory_order_relaxed);
    std::size_t room = capacity() - (head - producer_.cached_tail);
    if (room < items.size()) {
      producer_.cached_tail = consumer_.tail.load(std::memory_order_acquire);
      room = capacity() - (head - producer_.cached_tail);
    }
    const std::size_t n = room < items.size() ? room : items.size();
    // One copy per contiguous run of slots (two when the batch wraps).
    const std::size_t first = std::min(n, capacity() - (head & mask_));
    MoveIntoRun(Address(head), items.data(), first);
    MoveIntoRun(Address(head + first), items.data() + first, n - first);
    if (n) producer_.head.store(head + n, std::memory_order_release);
    return n;
  }

  /// Eviction mode only: pushes, first removing the oldest element if the ring is full.
  /// Returns true when an element was evicted; it is moved to *evicted when that is set,
  /// else destroyed.
  bool PushEvictingOldest(T&& value, T* evicted = nullptr) {
    VTP_CHECK(claims_ != nullptr);
    const std::size_t head = producer_.head.load(std::memory_order_relaxed);
    bool removed = false;
    while (!HasRoomAt(head)) {
      if (RemoveOldest(evicted, /*by_producer=*/true)) {
        removed = true;
        break;
      }
    }
    ::new (Address(head)) T(std::move(value));
    producer_.head.store(head + 1, std::memory_order_release);
    return removed;
  }

  // ---- consumer side -----------------------------------------------------------------

  /// Moves the oldest element into `out`; false when empty.
  bool TryPop(T& out) {
    if (claims_) return RemoveOldest(&out, /*by_producer=*/false);
    const std::size_t tail = consumer_.tail.load(std::memory_order_relaxed);
    if (!HasDataAt(tail)) return false;
    out = std::move(*Address(tail));
    Destroy(tail);
    consumer_.tail.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Moves up to out.size() elements into `out`, oldest first; returns how many.
  std::size_t TryPopBatch(std::span<T> out) {
    if (claims_) {
      std::size_t n = 0;
      while (n < out.size() && RemoveOldest(&out[n], /*by_producer=*/false)) ++n;
      return n;
    }
    const std::size_t tail = consumer_.tail.load(std::memory_order_relaxed);
    std::size_t available = consumer_.cached_head - tail;
    if (available < out.size()) {
      consumer_.cached_head = producer_.head.load(std::memory_order_acquire);
      available = consumer_.cached_head - tail;
    }
    const std::size_t n = available < out.size() ? available : out.size();
    const std::size_t first = std::min(n, capacity() - (tail & mask_));
    MoveOutOfRun(out.data(), Address(tail), first);
    MoveOutOfRun(out.data() + first, Address(tail + first), n - first);
    if (n) consumer_.tail.store(tail + n, std::memory_order_release);
    return n;
  }

  /// The oldest element without removing it, or nullptr. Plain mode only: in eviction
  /// mode the producer could remove it under the caller.
  T* Front() {
    VTP_CHECK(claims_ == nullptr);
    const std::size_t tail = consumer_.tail.load(std::memory_order_relaxed);
    return HasDataAt(tail) ? Address(tail) : nullptr;
  }

  /// Removes the element Front() returned. Plain mode only.
  void PopFront() {
    VTP_CHECK(claims_ == nullptr);
    const std::size_t tail = consumer_.tail.load(std::memory_order_relaxed);
    VTP_CHECK(HasDataAt(tail));
    Destroy(tail);
    consumer_.tail.store(tail + 1, std::memory_order_release);
  }

 private:
  /// Items of whole cache lines start on one, so that each covers no extra line.
  static constexpr std::size_t kSlotAlign =
      sizeof(T) % 64 == 0 && alignof(T) < 64 ? 64 : alignof(T);
  struct Slot {
    alignas(kSlotAlign) std::byte bytes[sizeof(T)];
  };
  static_assert(sizeof(Slot) == sizeof(T), "slots must be contiguous Ts for run copies");
  static constexpr std::size_t kSlotsAlign = std::max(kIndexBlockBytes, alignof(Slot));

  /// Batches of large trivially copyable items are copied as bytes, one C library memcpy
  /// per contiguous run: item by item, the compiler's inline copy of a fixed 1 KiB (rep
  /// movsq) ran at a third of the speed. (For one item the inline copy is the faster.)
  static constexpr bool kCopiesAsBytes = std::is_trivially_copyable_v<T> && sizeof(T) >= 256;
  static void CopyBytes(void* to, const void* from, std::size_t count) {
    std::size_t bytes = count * sizeof(T);
    asm("" : "+r"(bytes));  // a size unknown to the compiler: it calls memcpy
    if (bytes != 0) std::memcpy(to, from, bytes);
  }
  /// Small trivially copyable items are copied inline, a cache line's worth (64 bytes, a
  /// few vector moves) at a time. ring_bench's 8-byte batches, variants run alternately
  /// on a loaded machine (load 2-4, docs/benchmarks.md): item by item through the index
  /// mask 1.46-1.73x boost, a memcpy call per run (what a plain loop over the run
  /// compiles to) 1.05-1.16x, this 1.67-1.97x.
  static constexpr std::size_t kLineBytes = 64;
  static constexpr bool kCopiesByLines =
      std::is_trivially_copyable_v<T> && !kCopiesAsBytes && kLineBytes % sizeof(T) == 0;
  static void CopyLines(T* to, const T* from, std::size_t count) {
    constexpr std::size_t kPerLine = kLineBytes / sizeof(T);
    std::size_t i = 0;
    for (; i + kPerLine <= count; i += kPerLine) __builtin_memcpy(to + i, from + i, kLineBytes);
    for (; i < count; ++i) __builtin_memcpy(to + i, from + i, sizeof(T));
  }
  /// Constructs `count` Ts in the raw slots at `to` from `from` (moved from).
  static void MoveIntoRun(T* to, T* from, std::size_t count) {
    if constexpr (kCopiesAsBytes) {
      CopyBytes(to, from, count);
    } else if constexpr (kCopiesByLines) {
      CopyLines(to, from, count);
    } else {
      for (std::size_t i = 0; i < count; ++i) ::new (to + i) T(std::move(from[i]));
    }
  }
  /// Moves `count` Ts out of the slots at `from` into `to`, destroying them in the slots.
  static void MoveOutOfRun(T* to, T* from, std::size_t count) {
    if constexpr (kCopiesAsBytes) {
      CopyBytes(to, from, count);
    } else if constexpr (kCopiesByLines) {
      CopyLines(to, from, count);
    } else {
      for (std::size_t i = 0; i < count; ++i) {
        to[i] = std::move(from[i]);
        from[i].~T();
      }
    }
  }

  T* Address(std::size_t index) {
    return std::launder(reinterpret_cast<T*>(slots_[index & mask_].bytes));
  }
  void Destroy(std::size_t index) { Address(index)->~T(); }

  /// Eviction mode: removes the oldest element (moving it to *out when out is set).
  /// Called by the consumer (to pop) or by the producer (to evict). Returns false when
  /// the ring was empty, or, for the producer, when the consumer freed room meanwhile.
  bool RemoveOldest(T* out, bool by_producer) {
    for (;;) {
      const std::size_t tail = consumer_.tail.load(std::memory_order_acquire);
      const std::size_t head = producer_.head.load(std::memory_order_acquire);
      if (tail == head) return false;
      if (by_producer && head - tail <= mask_) return false;  // room appeared
      std::atomic<std::uint8_t>& claim = claims_[tail & mask_];
      if (claim.exchange(1, std::memory_order_acquire) != 0) {  // the other side has it
        CpuPause();
        continue;
      }
      if (consumer_.tail.load(std::memory_order_acquire) != tail) {
        claim.store(0, std::memory_order_release);
        continue;
      }
      if (out) *out = std::move(*Address(tail));
      Destroy(tail);
      consumer_.tail.store(tail + 1, std::memory_order_release);
      claim.store(0, std::memory_order_release);
      return true;
    }
  }

  /// The slots start on a 128-byte boundary: a batch of whole cache lines of items covers
  /// no line of a neighbouring batch or of another heap object.
  struct SlotsDelete {
    void operator()(Slot* slots) const {
      ::operator delete[](slots, std::align_val_t{kSlotsAlign});
    }
  };
  const std::unique_ptr<Slot[], SlotsDelete> slots_;
  const std::unique_ptr<std::atomic<std::uint8_t>[]> claims_;
};

}  // namespace vtp
