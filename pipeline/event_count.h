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
///
/// A notify ends the waiters' epoch and takes their announcements with it; a waiter that
/// withdraws (CancelWait, or Wait returning) takes back its announcement only if it is
/// still in the current epoch. So a producer that pushes many messages while its woken
/// consumer has not run yet wakes it once, not at every push.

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

  /// Announces the caller as a waiter of the current epoch, whose number it returns.
  Key PrepareWait() {
    const std::uint64_t before = word_.fetch_add(1, std::memory_order_seq_cst);
    internal::HeavyBarrier();
    return EpochOf(before);
  }
  /// Withdraws the announcement that PrepareWait returned `key` for (nothing when a
  /// notify has taken it already).
  void CancelWait(Key key) { Withdraw(key); }

  /// Parks until notified after PrepareWait returned `key`, or until `timeout_ns`
  /// passes (negative: no timeout), then withdraws. Spurious returns are allowed.
  void Wait(Key key, std::int64_t timeout_ns);

  void NotifyIfWaiting() {
    if (HasWaitersAfterStore()) WakeWaiters();
  }
  /// The notifier's half of the Dekker pattern: after publishing its data, whether a
  /// waiter has announced itself since the last notify (then WakeWaiters, or decide
  /// first whether to).
  bool HasWaitersAfterStore() {
#if defined(__SANITIZE_THREAD__)
    // ThreadSanitizer models neither fences nor membarrier; a seq_cst read-modify-write
    // orders the same way and is what it understands.
    return WaitersOf(word_.fetch_add(0, std::memory_order_seq_cst)) != 0;
#else
    if (kAsymmetric) {
      std::atomic_signal_fence(std::memory_order_seq_cst);
    } else {
      std::atomic_thread_fence(std::memory_order_seq_cst);
    }
    return WaitersOf(word_.load(std::memory_order_relaxed)) != 0;
#endif
  }
  /// Wakes the waiters announced since the last notify, if there are any. A notify takes
  /// the announcements with it (they belong to the epoch it ends), so of many notifiers
  /// only the first after a PrepareWait makes the system call: the others find no waiter,
  /// even while the woken thread has not run yet.
  void WakeWaiters();
  /// Ends the epoch and wakes every parked waiter, announced or not.
  void NotifyAll();

 private:
  // One word, so that an announcement and its epoch change together: the epoch in the
  // high half (the futex word), the waiters announced in it in the low half.
  static constexpr int kEpochShift = 32;
  static constexpr std::uint64_t kWaitersMask = (std::uint64_t{1} << kEpochShift) - 1;
  static Key EpochOf(std::uint64_t word) { return static_cast<Key>(word >> kEpochShift); }
  static std::uint64_t WaitersOf(std::uint64_t word) { return word & kWaitersMask; }
  static std::uint64_t NextEpoch(std::uint64_t word) {
    return (word & ~kWaitersMask) + (std::uint64_t{1} << kEpochShift);
  }
  void Withdraw(Key key) {
    std::uint64_t word = word_.load(std::memory_order_relaxed);
    while (EpochOf(word) == key && WaitersOf(word) != 0) {
      if (word_.compare_exchange_weak(word, word - 1, std::memory_order_seq_cst)) return;
    }
  }
  /// The epoch half of word_, for the futex calls.
  std::uint32_t* EpochWord();

  inline static const bool kAsymmetric = internal::AsymmetricBarrierAvailable();

  std::atomic<std::uint64_t> word_{0};
  static_assert(std::atomic<std::uint64_t>::is_always_lock_free);
};

}  // namespace vtp
