#pragma once
/// @file
/// FramedDecoder: a lab's own binary frame, described by a FramedLayout (which the stage
/// fills from graph parameters). On the wire, in this order:
///
///   sync (1–8 bytes) | sequence? | timestamp? | count? | samples | crc?
///
/// - Integers (sequence u8/u16/u32, timestamp u32/u64, count u8/u16, CRC) and multi-byte
///   samples use the layout's byte order (`big_endian`).
/// - Samples: u8, u16, i16, f32 (IEEE 754; NaN or ±inf → bad_value), or u12 packed: two
///   12-bit samples a, b (a first) in 3 bytes, the 24-bit word a | b << 12 stored in the
///   layout's order: little endian → a[7:0], b[3:0] a[11:8], b[11:4]; big endian →
///   a[11:4], a[3:0] b[11:8], b[7:0]. An odd count ends with a half-used triple (b = 0,
///   not checked).
/// - Taxel count: rows × cols; with a count field it must equal rows × cols (else
///   bad_length), or, with cols = 0, it gives the columns: cols = count / rows (count a
///   multiple of rows, 1 ≤ count ≤ kMaxDecodedTaxels; else bad_length).
/// - CRC (none, CRC-16/CCITT-FALSE or CRC-32C, see crc.h) over every byte after the
///   sync up to the last sample byte, or from the first sync byte with
///   `crc_covers_sync`.
/// A frame that fails a check is dropped and the search for a sync restarts one byte
/// after the start of its sync (the bytes up to the next sync then count as
/// garbage_bytes). No sequence-gap logic (the stage's business).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "stages/serial/frame_decoder.h"

namespace vtp::serial {

enum class FramedInt : std::uint8_t { kNone, kU8, kU16, kU32, kU64 };
enum class FramedSample : std::uint8_t { kU8, kU12Packed, kU16, kI16, kF32 };
enum class FramedCrc : std::uint8_t { kNone, kCrc16CcittFalse, kCrc32c };

struct FramedLayout {
  std::vector<std::uint8_t> sync = {0xA5, 0x5A};
  FramedInt sequence = FramedInt::kNone;   ///< none, u8, u16, u32
  FramedInt timestamp = FramedInt::kNone;  ///< none, u32, u64
  double ticks_per_s = 0;                  ///< of the timestamp (> 0 when there is one)
  FramedInt count = FramedInt::kNone;      ///< none, u8, u16: taxel count field
  std::int32_t rows = 0;
  std::int32_t cols = 0;  ///< 0: from the count field
  FramedSample sample = FramedSample::kU16;
  bool big_endian = false;
  FramedCrc crc = FramedCrc::kNone;
  bool crc_covers_sync = false;

  /// What is wrong with the layout, or "".
  std::string Check() const;
  /// Largest frame on the wire, bytes.
  std::size_t MaxFrameBytes() const;
};

/// Bytes from hex text ("A5 5A", "a55a", "0xA5,0x5A"); false on a bad digit or an odd count.
bool ParseHexBytes(std::string_view text, std::vector<std::uint8_t>* out);
/// Names of the enums as graph parameters would spell them ("u16", "u12", "crc32c", ...).
bool ParseFramedInt(std::string_view name, FramedInt* out);
bool ParseFramedSample(std::string_view name, FramedSample* out);
bool ParseFramedCrc(std::string_view name, FramedCrc* out);

class FramedDecoder final : public FrameDecoder {
 public:
  /// `layout` must pass Check() (throws std::invalid_argument otherwise).
  explicit FramedDecoder(FramedLayout layout);

  void Feed(std::span<const std::uint8_t> bytes, const OnFrame& on_frame) override;
  void Reset() override { buf_.clear(); }
  double device_ticks_per_s() const override {
    return layout_.timestamp == FramedInt::kNone ? 0.0 : layout_.ticks_per_s;
  }

 private:
  /// Handles the frame whose sync starts at buf_[pos]: returns the bytes to drop (the
  /// frame, or 1 to resync after a bad one), 0 while it is incomplete.
  std::size_t TryFrame(const OnFrame& on_frame, std::size_t pos);
  std::uint64_t ReadInt(const std::uint8_t* p, int bytes) const;
  bool UnpackSamples(const std::uint8_t* p, int count);

  FramedLayout layout_;
  int seq_bytes_ = 0, time_bytes_ = 0, count_bytes_ = 0, crc_bytes_ = 0;
  std::size_t header_bytes_ = 0;  // sync through the count field
  std::vector<std::uint8_t> buf_;
  DecodedFrame frame_;
};

}  // namespace vtp::serial
