#pragma once
/// @file
/// TactileEventBuffer: the events one frame produced, in a fixed-capacity array, so the
/// pure algorithms report events without allocating and their stages emit them in order.

#include <array>
#include <span>

#include "pipeline/check.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

template <int kCapacity>
class TactileEventBuffer {
 public:
  static constexpr int kMaxEvents = kCapacity;

  void Clear() { count_ = 0; }
  /// Appends an event; the capacity is sized for the worst case of its producer.
  void Add(const TactileEvent& event) {
    VTP_CHECK(count_ < kCapacity);
    events_[static_cast<std::size_t>(count_++)] = event;
  }
  int size() const { return count_; }
  bool empty() const { return count_ == 0; }
  const TactileEvent& operator[](int i) const { return events_[static_cast<std::size_t>(i)]; }
  std::span<const TactileEvent> view() const {
    return {events_.data(), static_cast<std::size_t>(count_)};
  }
  std::span<TactileEvent> mutable_view() {
    return {events_.data(), static_cast<std::size_t>(count_)};
  }

 private:
  int count_ = 0;
  std::array<TactileEvent, kCapacity> events_{};
};

}  // namespace vtp
