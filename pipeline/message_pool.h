#pragma once
/// @file
/// Pooled messages: large payloads (tactile frames, point clouds, optical frames) live in
/// slots of a pool owned by the output port that emits them, and travel through the
/// rings as pointers to their slot.
///
/// The producer takes a free slot, writes the message into it in place and hands the
/// slot to each edge of its port with a reference count of the number of edges; each
/// consumer reads the message where it lies, and the last reader's release returns the
/// slot. The pool grows only while the graph is wired (each edge reserves its capacity
/// plus what its reader may hold), so a running graph never finds it empty and never
/// allocates. Only the producer's thread takes slots; its own releases go straight back
/// onto its list, and releases from other threads onto a lock-free stack that the
/// producer takes whole when its own list runs out:
/// nothing is ever popped from the shared stack one node at a time, so there is no ABA.
/// The producer takes the slots given back first, newest first, and the never-used
/// reserve only when none are: a chain on one thread then cycles through two or three
/// slots that stay in the core's cache, not through every slot its edges reserved.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/message.h"

namespace vtp {

/// Payloads of at least this many bytes travel by slot (kPooledPayload): a ContactSet
/// (904 bytes) does, so a fan-out of it copies it once instead of once per edge, and the
/// rings of its edges hold 8-byte pointers, not 64 KiB of messages cycling through the
/// cache.
inline constexpr std::size_t kPooledPayloadBytes = 512;

template <class T>
inline constexpr bool kPooledPayload = sizeof(T) >= kPooledPayloadBytes;

/// A token for the calling thread, unique over the process's life (never 0, never reused,
/// unlike a thread id or a thread-local's address). Defined in one translation unit, so
/// that shared-library builds hold one counter.
std::uint64_t ThisThreadToken();

template <class T>
class MessagePool;

template <class T>
struct PoolSlot {
  Message<T> message;
  std::atomic<int> refs{0};
  PoolSlot* next = nullptr;  ///< free-list link
};

template <class T>
class MessagePool {
 public:
  using Slot = PoolSlot<T>;

  /// Adds `count` slots (allocates: wiring time only).
  void Reserve(std::size_t count) {
    if (count == 0) return;
    blocks_.push_back(std::make_unique<Slot[]>(count));
    Slot* block = blocks_.back().get();
    for (std::size_t i = count; i-- > 0;) {  // the reserve is taken in address order
      block[i].next = reserve_;
      reserve_ = &block[i];
    }
    capacity_ += count;
  }
  std::size_t capacity() const { return capacity_; }

  /// The producer's thread: a free slot holding whatever its last user left.
  /// @throws std::logic_error when every slot is in use, which the reservations rule out
  /// unless a reader holds messages beyond what its port allows.
  Slot* Acquire() {
    const std::uint64_t thread = ThisThreadToken();
    if (producer_thread_.load(std::memory_order_relaxed) != thread) {
      producer_thread_.store(thread, std::memory_order_relaxed);
    }
    if (hot_ == nullptr && returned_.load(std::memory_order_relaxed) != nullptr) {
      hot_ = returned_.exchange(nullptr, std::memory_order_acquire);
    }
    Slot*& list = hot_ != nullptr ? hot_ : reserve_;
    if (list == nullptr) {
      throw std::logic_error("message pool of " + std::to_string(capacity_) +
                             " slots exhausted (a reader holds more than its edge allows)");
    }
    Slot* slot = list;
    list = slot->next;
    return slot;
  }

  /// Any thread: drops one reference; the last one returns the slot. The last holder
  /// skips the atomic decrement (no other thread can touch the count then; the next
  /// send sets it anew), and a slot released on the producer's own thread (a chain in
  /// one group) goes straight back onto the producer's list: a frame through such a
  /// chain then costs no locked instruction in the pool.
  static void Release(MessagePool* pool, Slot* slot) {
    if (slot->refs.load(std::memory_order_acquire) != 1 &&
        slot->refs.fetch_sub(1, std::memory_order_acq_rel) != 1) {
      return;
    }
    if (pool->producer_thread_.load(std::memory_order_relaxed) == ThisThreadToken()) {
      pool->Unuse(slot);
    } else {
      pool->Return(slot);
    }
  }
  /// The producer's thread: a slot it took but never handed to an edge.
  void Unuse(Slot* slot) {
    slot->next = hot_;
    hot_ = slot;
  }

 private:
  void Return(Slot* slot) {
    slot->next = returned_.load(std::memory_order_relaxed);
    while (!returned_.compare_exchange_weak(slot->next, slot, std::memory_order_release,
                                            std::memory_order_relaxed)) {
    }
  }

  std::vector<std::unique_ptr<Slot[]>> blocks_;
  std::size_t capacity_ = 0;
  Slot* hot_ = nullptr;                   ///< the producer's: given back, taken whole
  Slot* reserve_ = nullptr;               ///< the producer's: never used yet
  std::atomic<Slot*> returned_{nullptr};  ///< released by readers, taken whole
  /// The thread that last took a slot (ThisThreadToken; 0: none yet). Only that thread
  /// writes it, and a reader compares it with its own token: a stale value is never
  /// another live thread's, since tokens are not reused.
  std::atomic<std::uint64_t> producer_thread_{0};
};

}  // namespace vtp
