#pragma once
/// @file
/// An edge of the graph: one SPSC ring between one output port and one input port,
/// with its overflow policy, wake-ups and counters.

#include <algorithm>
#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include "pipeline/check.h"
#include "pipeline/event_count.h"
#include "pipeline/message.h"
#include "pipeline/message_pool.h"
#include "pipeline/metrics.h"
#include "pipeline/ring_buffer.h"

namespace vtp {

/// What a producer does when the edge is full.
enum class Overflow {
  kBlock,       ///< wait for room: lossless (replay, benchmarks, recording)
  kDropOldest,  ///< evict the oldest message: live sensors keep the newest
  kDropNewest,  ///< discard the new message
};

std::string_view OverflowName(Overflow overflow);

class Stage;

/// The type-independent part of an edge, as the executor and metrics see it.
class EdgeBase {
 public:
  EdgeBase(std::string name, Overflow overflow) : name_(std::move(name)), overflow_(overflow) {}
  virtual ~EdgeBase() = default;
  EdgeBase(const EdgeBase&) = delete;
  EdgeBase& operator=(const EdgeBase&) = delete;

  const std::string& name() const { return name_; }
  Overflow overflow() const { return overflow_; }
  EdgeMetrics& metrics() { return metrics_; }
  const EdgeMetrics& metrics() const { return metrics_; }

  /// Consumer side: a message is waiting. Not virtual: the executor asks it of every
  /// queue input in every pass.
  bool HasData() { return indices_->HasData(); }
  /// Whether a push would find room; edges that drop always have room.
  bool HasRoom() { return overflow_ != Overflow::kBlock || indices_->HasRoom(); }
  /// Whether `count` pushes would find room (count at most the capacity).
  bool HasRoomFor(std::size_t count) {
    return overflow_ != Overflow::kBlock || indices_->HasRoomFor(count);
  }
  std::size_t SizeApprox() const { return indices_->SizeApprox(); }
  std::size_t capacity() const { return indices_->capacity(); }

  /// Wiring done by the executor before threads start. A producer in another group that
  /// found this (blocking) edge full is woken once `resume_room` slots are free again,
  /// not at every pop (the executor waits for as much room: hysteresis).
  void SetWakeups(EventCount* consumer_group, EventCount* producer_group, bool same_group,
                  const std::atomic<bool>* aborting, std::size_t resume_room = 1) {
    consumer_wake_ = consumer_group;
    producer_wake_ = producer_group;
    same_group_ = same_group;
    aborting_ = aborting;
    wake_producer_at_size_ =
        capacity() - std::min(std::max<std::size_t>(resume_room, 1), capacity());
  }

  Stage* producer = nullptr;
  Stage* consumer = nullptr;

 protected:
  /// Set by Edge<T>: the ring's indices.
  SpscRingIndices* indices_ = nullptr;

  template <class Ring>
  void AfterPush(Ring& ring) {
    metrics_.pushed.Add();
    metrics_.depth_high_water.RaiseTo(ring.SizeIfAbove(metrics_.depth_high_water.Get()));
    // Within one group the consumer runs on this thread: nobody to wake.
    if (!same_group_ && consumer_wake_) consumer_wake_->NotifyIfWaiting();
  }
  void AfterPop() {
    metrics_.popped.Add();
    if (overflow_ == Overflow::kBlock && producer_wake_ && !same_group_ &&
        producer_wake_->HasWaitersAfterStore() &&
        indices_->SizeAfterPop() <= wake_producer_at_size_) {
      producer_wake_->WakeWaiters();
    }
  }
  /// Waits for room on a full blocking edge; false when the graph is aborting.
  template <class Ring>
  bool WaitForRoom(Ring& ring) {
    // Within one thread the executor checks room before running a stage, so a full
    // blocking edge here means a stage emitted more in one Process call than the edge
    // holds, and waiting would never end. The executor reports it as the stage failing.
    if (same_group_) {
      throw std::runtime_error("edge " + name_ +
                               " is full: the stage emitted more messages in "
                               "one Process call than its capacity (" +
                               std::to_string(ring.capacity()) + ")");
    }
    while (!ring.HasRoom()) {
      if (aborting_ && aborting_->load(std::memory_order_acquire)) return false;
      if (producer_wake_ == nullptr) continue;
      const EventCount::Key key = producer_wake_->PrepareWait();
      if (ring.HasRoom()) {
        producer_wake_->CancelWait(key);
        break;
      }
      producer_wake_->Wait(key, 1'000'000);
    }
    return true;
  }

 private:
  std::string name_;
  Overflow overflow_;
  EdgeMetrics metrics_;
  EventCount* consumer_wake_ = nullptr;
  EventCount* producer_wake_ = nullptr;
  bool same_group_ = true;
  std::size_t wake_producer_at_size_ = 0;
  const std::atomic<bool>* aborting_ = nullptr;
};

/// An edge of payload type T. Small payloads travel in the ring by value; large ones
/// (kPooledPayload) stay in their producer's MessagePool and the ring holds slot pointers,
/// each holding one reference that the reader (or an eviction) gives back.
template <class T>
class Edge final : public EdgeBase {
 public:
  static constexpr bool kPooled = kPooledPayload<T>;
  using Item = std::conditional_t<kPooled, PoolSlot<T>*, Message<T>>;

  Edge(std::string name, std::size_t capacity, Overflow overflow,
       std::shared_ptr<MessagePool<T>> pool = nullptr)
      : EdgeBase(std::move(name), overflow),
        ring_(capacity,
              overflow == Overflow::kDropOldest ? Eviction::kAllowed : Eviction::kForbidden),
        pool_(std::move(pool)) {
    if constexpr (kPooled) VTP_CHECK(pool_ != nullptr);
    indices_ = &ring_;
  }

  /// Producer side: applies the overflow policy; every loss is counted (and, for a
  /// pooled message, its reference given back).
  template <class M>
  void Push(M&& item) {
    Emplace(std::forward<M>(item));
  }

  /// Producer side: constructs the ring's item in its slot from `args` (a Message's
  /// fields, or an Item), with the overflow policy. A pooled slot that is not sent
  /// (dropped, or evicted later) has its reference given back.
  template <class... Args>
  void Emplace(Args&&... args) {
    switch (overflow()) {
      case Overflow::kBlock:
        // TryEmplace constructs only when it succeeds, so forwarding again is safe.
        while (!ring_.TryEmplace(std::forward<Args>(args)...)) {
          if (!WaitForRoom(ring_)) {
            metrics().dropped_newest.Add();  // only while aborting
            DiscardUnsent(args...);
            return;
          }
        }
        break;
      case Overflow::kDropNewest:
        if (!ring_.TryEmplace(std::forward<Args>(args)...)) {
          metrics().dropped_newest.Add();
          DiscardUnsent(args...);
          return;
        }
        break;
      case Overflow::kDropOldest:
        // An evicted Message<T> is destroyed in the ring; an evicted slot is handed back.
        if constexpr (kPooled) {
          Item evicted = nullptr;
          if (ring_.PushEvictingOldest(Item(std::forward<Args>(args)...), &evicted)) {
            metrics().dropped_oldest.Add();
            Discard(evicted);
          }
        } else if (ring_.PushEvictingOldest(Item(std::forward<Args>(args)...))) {
          metrics().dropped_oldest.Add();
        }
        break;
    }
    AfterPush(ring_);
  }

  /// Consumer side.
  bool Pop(Item& out) {
    if (!ring_.TryPop(out)) return false;
    AfterPop();
    return true;
  }

  /// Pooled edges: the pool the slots come from and return to.
  const std::shared_ptr<MessagePool<T>>& pool() const { return pool_; }

 private:
  void Discard(Item& item) {
    if constexpr (kPooled) MessagePool<T>::Release(pool_.get(), item);
  }
  /// A pooled push's one argument is the slot that was not sent.
  template <class... Args>
  void DiscardUnsent(Args&... args) {
    if constexpr (kPooled) {
      static_assert(sizeof...(Args) == 1, "a pooled edge pushes one slot pointer");
      Item item(args...);
      Discard(item);
    }
  }

  SpscRing<Item> ring_;
  std::shared_ptr<MessagePool<T>> pool_;
};

}  // namespace vtp
