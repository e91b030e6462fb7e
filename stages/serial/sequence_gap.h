#pragma once
/// @file
/// SequenceGapCounter: frames lost, from the gaps in a device's frame counter.
///
/// The counter's width is not on the wire, so a step backwards is read as a wrap of the
/// narrowest counter (8, 16, 32 or 64 bits) that holds the previous value, when that
/// value lies in its upper half (a counter near its end); otherwise as a restart of the device's
/// counter, which loses nothing that can be counted.

#include <cstdint>

namespace vtp::serial {

class SequenceGapCounter {
 public:
  /// The frames missing before `sequence` (0 for the first one after Reset).
  std::uint64_t Next(std::uint64_t sequence) {
    const bool first = !has_last_;
    const std::uint64_t last = last_;
    has_last_ = true;
    last_ = sequence;
    if (first) return 0;
    if (sequence > last) return sequence - last - 1;
    if (sequence == last) return 0;  // a repeat: nothing lost
    for (int bits : {8, 16, 32}) {
      const std::uint64_t modulus = std::uint64_t{1} << bits;
      if (last < modulus) {
        if (last < modulus / 2) break;  // a restart, not a wrap
        return (modulus - 1 - last) + sequence;
      }
    }
    if (last >= (std::uint64_t{1} << 63)) return (~std::uint64_t{0} - last) + sequence;
    ++restarts_;
    return 0;
  }
  /// Forgets the last value (the device was reopened).
  void Reset() { has_last_ = false; }
  std::uint64_t restarts() const { return restarts_; }

 private:
  bool has_last_ = false;
  std::uint64_t last_ = 0;
  std::uint64_t restarts_ = 0;
};

}  // namespace vtp::serial
