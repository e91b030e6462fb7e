#include "pipeline/event_count.h"

#include "pipeline/check.h"

#include <bit>

#include <linux/futex.h>
#include <linux/membarrier.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

namespace vtp {

namespace internal {

bool AsymmetricBarrierAvailable() {
#if defined(__SANITIZE_THREAD__)
  return false;
#else
  static const bool available = [] {
    const long commands = syscall(SYS_membarrier, MEMBARRIER_CMD_QUERY, 0, 0);
    if (commands < 0 || (commands & MEMBARRIER_CMD_PRIVATE_EXPEDITED) == 0) return false;
    return syscall(SYS_membarrier, MEMBARRIER_CMD_REGISTER_PRIVATE_EXPEDITED, 0, 0) == 0;
  }();
  return available;
#endif
}

void HeavyBarrier() {
  if (AsymmetricBarrierAvailable()) {
    // Notifiers rely on it; after registration it cannot fail.
    VTP_CHECK(syscall(SYS_membarrier, MEMBARRIER_CMD_PRIVATE_EXPEDITED, 0, 0) == 0);
  } else {
#if !defined(__SANITIZE_THREAD__)  // under TSan the seq_cst read-modify-writes order it
    std::atomic_thread_fence(std::memory_order_seq_cst);
#endif
  }
}

}  // namespace internal

std::uint32_t* EventCount::EpochWord() {
  static_assert(sizeof(word_) == sizeof(std::uint64_t));
  // The kernel reads the 32-bit half that holds the epoch.
  return reinterpret_cast<std::uint32_t*>(&word_) +
         (std::endian::native == std::endian::little ? 1 : 0);
}

void EventCount::Wait(Key key, std::int64_t timeout_ns) {
  if (EpochOf(word_.load(std::memory_order_acquire)) == key) {
    timespec timeout{};
    timespec* timeout_ptr = nullptr;
    if (timeout_ns >= 0) {
      timeout.tv_sec = static_cast<time_t>(timeout_ns / 1'000'000'000);
      timeout.tv_nsec = static_cast<long>(timeout_ns % 1'000'000'000);
      timeout_ptr = &timeout;
    }
    syscall(SYS_futex, EpochWord(), FUTEX_WAIT_PRIVATE, key, timeout_ptr, nullptr, 0);
  }
  Withdraw(key);
}

void EventCount::WakeWaiters() {
  std::uint64_t word = word_.load(std::memory_order_relaxed);
  while (WaitersOf(word) != 0) {
    if (word_.compare_exchange_weak(word, NextEpoch(word), std::memory_order_seq_cst)) {
      syscall(SYS_futex, EpochWord(), FUTEX_WAKE_PRIVATE, INT32_MAX, nullptr, nullptr, 0);
      return;
    }
  }
}

void EventCount::NotifyAll() {
  std::uint64_t word = word_.load(std::memory_order_relaxed);
  while (!word_.compare_exchange_weak(word, NextEpoch(word), std::memory_order_seq_cst)) {
  }
  syscall(SYS_futex, EpochWord(), FUTEX_WAKE_PRIVATE, INT32_MAX, nullptr, nullptr, 0);
}

}  // namespace vtp
