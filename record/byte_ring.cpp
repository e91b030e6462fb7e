#include "record/byte_ring.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstring>

namespace vtp::record {

namespace {
constexpr std::int64_t kRecheckNs = 1'000'000;
}

ByteRing::ByteRing(std::size_t capacity_bytes) {
  const std::size_t n = std::bit_ceil(std::max<std::size_t>(capacity_bytes, 4096));
  buffer_.assign(n, 0);
  mask_ = n - 1;
}

bool ByteRing::TryWrite(const void* a, std::size_t na, const void* b, std::size_t nb) {
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  const std::uint64_t tail = tail_.load(std::memory_order_acquire);
  if (na + nb > buffer_.size() - (head - tail)) return false;
  std::uint64_t at = head;
  for (auto [p, n] : {std::pair{static_cast<const unsigned char*>(a), na},
                      std::pair{static_cast<const unsigned char*>(b), nb}}) {
    const std::size_t start = static_cast<std::size_t>(at) & mask_;
    const std::size_t first = std::min(n, buffer_.size() - start);
    if (first) std::memcpy(buffer_.data() + start, p, first);
    if (n > first) std::memcpy(buffer_.data(), p + first, n - first);
    at += n;
  }
  head_.store(at, std::memory_order_seq_cst);
  if (consumer_waiting_.load(std::memory_order_seq_cst)) Notify(consumer_waiting_);
  return true;
}

std::size_t ByteRing::Readable() const {
  return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                  tail_.load(std::memory_order_relaxed));
}

void ByteRing::Peek(std::size_t skip, void* out, std::size_t n) const {
  const std::size_t start =
      static_cast<std::size_t>(tail_.load(std::memory_order_relaxed) + skip) & mask_;
  const std::size_t first = std::min(n, buffer_.size() - start);
  auto* o = static_cast<unsigned char*>(out);
  if (first) std::memcpy(o, buffer_.data() + start, first);
  if (n > first) std::memcpy(o + first, buffer_.data(), n - first);
}

void ByteRing::Consume(std::size_t n) {
  tail_.store(tail_.load(std::memory_order_relaxed) + n, std::memory_order_seq_cst);
  if (producer_waiting_.load(std::memory_order_seq_cst)) Notify(producer_waiting_);
}

void ByteRing::Notify(std::atomic<bool>&) {
  std::lock_guard<std::mutex> lock(mutex_);
  cv_.notify_all();
}

void ByteRing::Close() {
  closed_.store(true, std::memory_order_seq_cst);
  Notify(consumer_waiting_);
}

void ByteRing::WaitForRoom(std::size_t n, std::int64_t timeout_ns) {
  std::unique_lock<std::mutex> lock(mutex_);
  producer_waiting_.store(true, std::memory_order_seq_cst);
  auto room = [&] {
    return buffer_.size() -
               (head_.load(std::memory_order_relaxed) - tail_.load(std::memory_order_seq_cst)) >=
           n;
  };
  if (!room()) {
    cv_.wait_for(lock, std::chrono::nanoseconds(std::min(timeout_ns, kRecheckNs)));
  }
  producer_waiting_.store(false, std::memory_order_relaxed);
}

void ByteRing::WaitForData(std::int64_t timeout_ns) {
  std::unique_lock<std::mutex> lock(mutex_);
  consumer_waiting_.store(true, std::memory_order_seq_cst);
  if (Readable() == 0 && !closed()) {
    cv_.wait_for(lock, std::chrono::nanoseconds(std::min(timeout_ns, kRecheckNs)));
  }
  consumer_waiting_.store(false, std::memory_order_relaxed);
}

}  // namespace vtp::record
