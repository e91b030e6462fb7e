#pragma once
/// @file
/// The envelope every payload travels in.

#include <cstdint>

namespace vtp {

/// A payload with its sequence number and two clocks: `stamp_ns`, when the producing
/// stage emitted it, and `origin_ns`, when the sensor sample it derives from entered the
/// pipeline (copied from input to output, so latency is measured end to end). Both are
/// nanoseconds on the graph's clock (steady clock, or simulated time).
template <class T>
struct Message {
  T payload{};
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  std::int64_t origin_ns = 0;
};

}  // namespace vtp
