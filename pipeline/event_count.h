#pragma once
/// @file
/// Event count: lets a thread park until another signals, at no cost to the signaller
/// while nobody is parked.
///
/// The waiter announces itself (PrepareWait), re-checks its condition, then parks
/// (Wait) or withdraws (CancelWait). The notifier publishes its data, then calls
/// NotifyIfWaiting, which is one load when no thread is parked. Sequentially
/// consistent fences on both sides make "waiter missed the data" and "notifier missed
/// the waiter" impossible at once (the Dekker pattern).

#include <atomic>
#include <cstdint>

namespace vtp {

class EventCount {
 public:
  using Key = std::uint32_t;

  Key PrepareWait() {
    waiters_.fetch_add(1, std::memory_order_seq_cst);
    StoreLoadBarrier();
    return epoch_.load(std::memory_order_acquire);
  }
  void CancelWait() { waiters_.fetch_sub(1, std::memory_order_seq_cst); }

  /// Parks until notified after PrepareWait returned `key`, or until `timeout_ns`
  /// passes (negative: no timeout). Spurious returns are allowed.
  void Wait(Key key, std::int64_t timeout_ns);

  void NotifyIfWaiting() {
#if defined(__SANITIZE_THREAD__)
    // ThreadSanitizer does not model fences; a seq_cst read-modify-write orders the
    // same way and is what it understands.
    if (waiters_.fetch_add(0, std::memory_order_seq_cst) != 0) NotifyAll();
#else
    StoreLoadBarrier();
    if (waiters_.load(std::memory_order_relaxed) != 0) NotifyAll();
#endif
  }
  void NotifyAll();

 private:
  static void StoreLoadBarrier() {
#if !defined(__SANITIZE_THREAD__)
    std::atomic_thread_fence(std::memory_order_seq_cst);
#endif
  }

  std::atomic<std::uint32_t> epoch_{0};
  std::atomic<std::uint32_t> waiters_{0};
};

}  // namespace vtp
