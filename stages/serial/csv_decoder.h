#pragma once
/// @file
/// CsvDecoder: the `csv` protocol of SerialTactile, one frame per text line, as an
/// Arduino or a microcontroller's printf writes it:
///
///   [device_ticks,] v0, v1, ..., v(rows·cols − 1) CR? LF
///
/// Values are separated by a comma, spaces or tabs (or a comma with spaces round it);
/// one trailing comma is accepted, an empty field between two commas is not. Each value
/// must parse in full as a finite number (raw counts, row-major). With a device time
/// column the first field is the device's clock in integer ticks (ticks_per_s). A line
/// with another number of values, an unparsable or non-finite value, or an empty field
/// is bad_value; a line longer than max_line_bytes is bad_length, skipped up to the next
/// LF (resynchronisation). Blank lines are ignored. After a reopen the first line is
/// usually a fragment, and is counted as bad_value. No sequence numbers.

#include <cstdint>
#include <span>
#include <vector>

#include "stages/serial/frame_decoder.h"

namespace vtp::serial {

struct CsvDecoderConfig {
  int rows = 16;
  int cols = 16;
  bool device_time_column = false;
  double device_ticks_per_s = 1e6;
  int max_line_bytes = 65536;
};

class CsvDecoder final : public FrameDecoder {
 public:
  /// @throws std::invalid_argument when rows × cols is not in 1 … kMaxDecodedTaxels.
  explicit CsvDecoder(const CsvDecoderConfig& config);
  void Feed(std::span<const std::uint8_t> bytes, const OnFrame& on_frame) override;
  void Reset() override;
  double device_ticks_per_s() const override {
    return config_.device_time_column ? config_.device_ticks_per_s : 0;
  }

 private:
  enum class LineResult { kFrame, kBlank, kBadValue };
  LineResult ParseLine(const char* begin, const char* end);

  CsvDecoderConfig config_;
  std::vector<char> line_;  ///< the line so far (capacity max_line_bytes, never grows)
  std::size_t line_size_ = 0;
  bool overflowed_ = false;  ///< the current line exceeded max_line_bytes
  DecodedFrame frame_;
};

}  // namespace vtp::serial
