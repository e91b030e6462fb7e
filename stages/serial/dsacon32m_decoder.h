#pragma once
/// @file
/// Dsacon32mDecoder: the Weiss Robotics DSACON32m tactile controller of the SCHUNK
/// SDH-2 hand, as SCHUNK's SDHLibrary (dsa.h, dsa.cpp, crc.h) drives it.
///
/// Implemented, from the library's description of the protocol:
/// - Packets (both directions): preamble 0xAA 0xAA 0xAA, packet id (u8), payload size
///   (u16 LE), payload, then, only when the size is > 0, a CRC-16 (u16 LE) over id,
///   both size bytes and the payload (Crc16Dsacon in crc.h: init 0xFFFF).
/// - Full frame (id 0x00, eDSA_FULL_FRAME), sent in push mode: timestamp u32 LE (ms of
///   the controller: GetAgeOfFrame compares it with PC milliseconds), flags u8 (bit 0:
///   RLE), then the texels of all matrices, matrix after matrix, each row-major with
///   cells_x columns (GetTexel: texel_offset[m] + y * cells_x + x).
///   Plain: one u16 LE per texel, 12-bit values. RLE: u16 LE units, bits 0–11 the value,
///   bits 12–15 the run length (0–15 texels).
/// - Push mode: command 0x03 (eDSA_CONFIGURE_DATA_ACQUISITION), payload flags (bit 7:
///   acquire, bit 0: RLE) and framerate u16 LE (SetFramerate). StartCommand sends
///   acquire + framerate; StopCommand framerate 0 without acquire, as Close() does.
///
/// Left out: the info handshake (query controller 0x01, sensor 0x02, matrix 0x0B info):
/// matrix sizes come from the configuration instead (the SDH-2: six matrices, proximal
/// 6 × 14 and distal 6 × 13 cells, i.e. cells_x = 6 columns). Masks, sensitivity,
/// thresholds and the controller's replies (0x03's error code included) are not
/// interpreted: every well-formed packet that is not a full frame is counted in
/// other_packets. Texel pitch (sMatrixInfo texel_width/height) is the stage's parameter.
///
/// Checks: garbage before a preamble → garbage_bytes; size above the largest packet
/// (the largest plain frame, at least 64 bytes for replies) → bad_length, resync one
/// byte after the preamble's first byte; CRC mismatch → bad_checksum; a frame too short
/// for timestamp + flags, a plain frame of the wrong size or an RLE stream of odd length
/// → bad_length; an RLE stream that does not fill exactly the configured texels, or a
/// plain texel > 4095 → bad_value (an RLE value cannot exceed 4095: it has 12 bits).
/// One DecodedFrame per matrix (`matrix` = its index; counts().frames counts these),
/// emitted only when the whole frame passed. After a rejected packet the bytes up to
/// the next preamble count as garbage_bytes. The protocol has no sequence number (has_sequence =
/// false); the timestamp is passed as sent (u32 ms, wraps after 49.7 days).

#include <cstdint>
#include <string>
#include <vector>

#include "stages/serial/frame_decoder.h"

namespace vtp::serial {

/// One tactile matrix of the controller, as the matrix info describes it.
struct DsaconMatrixSize {
  std::int32_t rows = 0;  ///< cells_y
  std::int32_t cols = 0;  ///< cells_x
};

struct Dsacon32mConfig {
  static constexpr int kMaxMatrices = 16;
  /// The matrices in the controller's order (the SDH-2's six by default).
  std::vector<DsaconMatrixSize> matrices = {{14, 6}, {13, 6}, {14, 6}, {13, 6}, {14, 6}, {13, 6}};
  bool rle = true;              ///< ask for RLE frames (the decoder accepts both)
  std::uint16_t framerate = 1;  ///< > 0: as fast as the controller can (about 30 fps)

  /// What is wrong with the configuration, or "" (1–16 matrices, each 1 ≤ rows × cols ≤
  /// kMaxDecodedTaxels).
  std::string Check() const;
  int TotalTexels() const;
};

/// Builds a DSACON32m packet (preamble, id, size, payload, CRC when size > 0).
std::vector<std::uint8_t> Dsacon32mPacket(std::uint8_t id,
                                          const std::vector<std::uint8_t>& payload);

class Dsacon32mDecoder final : public FrameDecoder {
 public:
  static constexpr std::uint8_t kFullFrameId = 0x00;
  static constexpr std::uint8_t kConfigureAcquisitionId = 0x03;
  static constexpr std::uint8_t kFlagRle = 1u << 0;
  static constexpr std::uint8_t kFlagAcquire = 1u << 7;
  static constexpr int kMinPayloadLimit = 64;  ///< room for the info replies (52 bytes)

  /// `config` must pass Check() (throws std::invalid_argument otherwise).
  explicit Dsacon32mDecoder(Dsacon32mConfig config);

  void Feed(std::span<const std::uint8_t> bytes, const OnFrame& on_frame) override;
  void Reset() override;
  std::vector<std::uint8_t> StartCommand() const override;
  std::vector<std::uint8_t> StopCommand() const override;
  double device_ticks_per_s() const override { return 1000.0; }
  /// Largest payload accepted (5 + 2 × texels, at least kMinPayloadLimit).
  int max_payload() const { return max_payload_; }

 private:
  /// Handles the packet whose preamble starts at buf_[pos]: returns the bytes to drop
  /// (the packet, or 1 to resync after a bad one), 0 while it is incomplete.
  std::size_t TryPacket(const OnFrame& on_frame, std::size_t pos);
  void HandleFrame(std::span<const std::uint8_t> payload, const OnFrame& on_frame);
  bool UnpackPlain(std::span<const std::uint8_t> texels);
  bool UnpackRle(std::span<const std::uint8_t> units);

  Dsacon32mConfig config_;
  int total_texels_ = 0;
  int max_payload_ = 0;
  std::vector<std::uint8_t> buf_;      // unconsumed bytes, capacity one packet + a read
  std::vector<std::uint16_t> texels_;  // the whole frame, all matrices, as sent
  DecodedFrame frame_;
};

}  // namespace vtp::serial
