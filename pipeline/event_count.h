#pragma once
/// @file
/// Event count: lets a thread park until another signals, at no cost to the signaller
/// while nobody is parked.
///
/// The waiter announces itself (PrepareWait), re-checks its condition, then parks
/// (Wait) or withdraws (CancelWait). The notifier publishes its data, then calls
/// NotifyIfWaiting. Correctness needs store→load ordering on both sides (the Dekker
/// pattern): either the waiter sees the data or the notifier sees the waiter. The
/// barrier is asymmetric: the waiter, already on its slow path, issues a process-wide
/// barrier (Linux membarrier), so the notifier needs only a compiler barrier and one
/// plain load — nothing a CPU has to wait for. Where membarrier is unavailable both
/// sides fall back to a full fence.

#include <atomic>
#include <cstdint>

namespace vtp {

namespace internal {
/// True once this process has registered for expedited membarrier.
bool AsymmetricBarrierAvailable();
/// The waiter's side: a full barrier on every CPU running this process's threads.
void HeavyBarrier();
}  // namespace internal

class EventCount {
 public:
  using Key = std::uint32_t;

  Key PrepareWait() {
    waiters_.fetch_add(1, std::memory_order_seq_cst);
    internal::HeavyBarrier();
    return epoch_.load(std::memory_order_acquire);
  }
  void CancelWait() { waiters_.fetch_sub(1, std::memory_order_seq_cst); }

  /// Parks until notified after PrepareWait returned `key`, or until `timeout_ns`
  /// passes (negative: no timeout). Spurious returns are allowed.
  void Wait(Key key, std::int64_t timeout_ns);

  void NotifyIfWaiting() {
    if (HasWaitersAfterStore()) NotifyAll();
  }
  /// The notifier's half of the Dekker pattern: after publishing its data, whether a
  /// waiter has announced itself (then NotifyAll, or decide first whether to).
  bool HasWaitersAfterStore() {
#if defined(__SANITIZE_THREAD__)
    // ThreadSanitizer models neither fences nor membarrier; a seq_cst read-modify-write
    // orders the same way and is what it understands.
    return waiters_.fetch_add(0, std::memory_order_seq_cst) != 0;
#else
    if (kAsymmetric) {
      std::atomic_signal_fence(std::memory_order_seq_cst);
    } else {
      std::atomic_thread_fence(std::memory_order_seq_cst);
    }
    return waiters_.load(std::memory_order_relaxed) != 0;
#endif
  }
  void NotifyAll();

 private:
  inline static const bool kAsymmetric = internal::AsymmetricBarrierAvailable();

  std::atomic<std::uint32_t> epoch_{0};
  std::atomic<std::uint32_t> waiters_{0};
};

}  // namespace vtp
