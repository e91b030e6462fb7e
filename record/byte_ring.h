#pragma once
/// @file
/// ByteRing: a single-producer single-consumer ring of bytes, allocated once. The
/// Record stage serializes on the graph thread into it and its writer thread drains it
/// to the file, so no file I/O ever runs on the graph thread.
///
/// A write is all or nothing (a record is never split between a full ring and a
/// retry). Either side may wait for the other: waits park on a condition variable that
/// the other side signals only when someone is waiting, and they re-check at least
/// every millisecond, so a missed signal costs at most that.

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

namespace vtp::record {

class ByteRing {
 public:
  /// Capacity is rounded up to a power of two (at least 4 KiB).
  explicit ByteRing(std::size_t capacity_bytes);

  std::size_t capacity() const { return buffer_.size(); }

  // Producer.
  /// Appends `a` then `b` if both fit; false (nothing written) otherwise.
  bool TryWrite(const void* a, std::size_t na, const void* b, std::size_t nb);
  /// Waits until `n` bytes are free, the consumer closed the ring, or `timeout_ns`.
  void WaitForRoom(std::size_t n, std::int64_t timeout_ns);
  /// Tells the consumer no more bytes will come.
  void Close();

  // Consumer.
  /// Bytes readable now.
  std::size_t Readable() const;
  /// Copies `n` readable bytes starting `skip` bytes in, without consuming them.
  void Peek(std::size_t skip, void* out, std::size_t n) const;
  /// Drops `n` readable bytes.
  void Consume(std::size_t n);
  /// Waits until bytes are readable, the ring is closed, or `timeout_ns` passes.
  void WaitForData(std::int64_t timeout_ns);
  bool closed() const { return closed_.load(std::memory_order_acquire); }

 private:
  void Notify(std::atomic<bool>& waiting);

  std::vector<unsigned char> buffer_;
  std::size_t mask_ = 0;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // written by the producer
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // written by the consumer
  alignas(64) std::atomic<bool> consumer_waiting_{false};
  std::atomic<bool> producer_waiting_{false};
  std::atomic<bool> closed_{false};
  std::mutex mutex_;
  std::condition_variable cv_;
};

}  // namespace vtp::record
