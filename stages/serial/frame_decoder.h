#pragma once
/// @file
/// FrameDecoder: turns the byte stream of a tactile device into frames. One decoder per
/// wire protocol of SerialTactile (`protocol:` dsacon32m, framed, csv); the stage feeds
/// it whatever read() returned, in any cut, and it calls back once per complete frame
/// that passes every check. Garbage before a sync is skipped (resynchronisation); a bad
/// CRC, a short or oversize frame or a bad value is counted and the frame dropped,
/// never emitted. Decoders are single-threaded (the stage's reader thread) and
/// allocate nothing per frame once warm.

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace vtp::serial {

/// Largest frame a decoder emits (the size of TactileFrame's buffer).
inline constexpr int kMaxDecodedTaxels = 1024;

/// One frame as the device sent it.
struct DecodedFrame {
  std::uint32_t matrix = 0;  ///< which sensor of the device (DSACON32m: the matrix index)
  std::int32_t rows = 0;
  std::int32_t cols = 0;
  std::array<float, kMaxDecodedTaxels> values{};  ///< row-major, raw counts as sent
  bool has_device_time = false;
  std::uint64_t device_time_ticks = 0;  ///< the device's own clock, in its ticks
  bool has_sequence = false;
  std::uint64_t sequence = 0;  ///< the device's frame counter (wraps as the device's does)
};

/// What a decoder skipped, by cause (the stage reports them as bad inputs).
struct DecoderCounts {
  std::uint64_t frames = 0;         ///< good frames emitted
  std::uint64_t garbage_bytes = 0;  ///< bytes skipped looking for a sync
  std::uint64_t bad_checksum = 0;   ///< CRC (or checksum) mismatch
  std::uint64_t bad_length = 0;     ///< size field impossible, short or oversize frame
  std::uint64_t bad_value = 0;      ///< a value out of range or unparsable (csv), wrong count
  std::uint64_t other_packets = 0;  ///< well-formed packets that are not frames (replies)
  std::uint64_t bad() const { return bad_checksum + bad_length + bad_value; }
};

class FrameDecoder {
 public:
  using OnFrame = std::function<void(const DecodedFrame&)>;
  virtual ~FrameDecoder() = default;
  /// Consumes `bytes` (any cut of the stream); calls `on_frame` per good frame, in order.
  virtual void Feed(std::span<const std::uint8_t> bytes, const OnFrame& on_frame) = 0;
  /// Forgets a partial frame (after the device was reopened).
  virtual void Reset() = 0;
  /// Bytes to send after opening the device (DSACON32m: start periodic frames), or none.
  virtual std::vector<std::uint8_t> StartCommand() const { return {}; }
  /// Bytes to send before closing it (DSACON32m: stop periodic frames), or none.
  virtual std::vector<std::uint8_t> StopCommand() const { return {}; }
  /// Ticks of the device clock per second (0 when the protocol has no device time).
  virtual double device_ticks_per_s() const { return 0; }
  const DecoderCounts& counts() const { return counts_; }

 protected:
  DecoderCounts counts_;
};

}  // namespace vtp::serial
