#include "stages/serial/csv_decoder.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace vtp::serial {
namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r'; }
bool IsSeparator(char c) { return c == ',' || IsSpace(c); }

const char* SkipSpace(const char* p, const char* end) {
  while (p < end && IsSpace(*p)) ++p;
  return p;
}

bool ParseValue(const char* begin, const char* end, float& out) {
  if (begin < end && *begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, out);
  return ec == std::errc() && ptr == end && std::isfinite(out);
}

bool ParseTicks(const char* begin, const char* end, std::uint64_t& out) {
  const auto [ptr, ec] = std::from_chars(begin, end, out);
  return ec == std::errc() && ptr == end;
}

}  // namespace

CsvDecoder::CsvDecoder(const CsvDecoderConfig& config) : config_(config) {
  const int taxels = config.rows * config.cols;
  if (config.rows < 1 || config.cols < 1 || taxels > kMaxDecodedTaxels) {
    throw std::invalid_argument("csv decoder: rows × cols = " + std::to_string(taxels) +
                                " must be in 1 … " + std::to_string(kMaxDecodedTaxels));
  }
  if (config.max_line_bytes < 1) throw std::invalid_argument("csv decoder: max_line_bytes < 1");
  line_.resize(static_cast<std::size_t>(config.max_line_bytes));
  frame_.rows = config.rows;
  frame_.cols = config.cols;
  frame_.has_device_time = config.device_time_column;
}

void CsvDecoder::Reset() {
  line_size_ = 0;
  overflowed_ = false;
}

void CsvDecoder::Feed(std::span<const std::uint8_t> bytes, const OnFrame& on_frame) {
  const char* p = reinterpret_cast<const char*>(bytes.data());
  const char* const end = p + bytes.size();
  while (p < end) {
    const char* newline =
        static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    const char* chunk_end = newline != nullptr ? newline : end;
    const auto chunk = static_cast<std::size_t>(chunk_end - p);
    if (!overflowed_) {
      if (line_size_ + chunk > line_.size()) {
        overflowed_ = true;
      } else {
        std::memcpy(line_.data() + line_size_, p, chunk);
        line_size_ += chunk;
      }
    }
    p = chunk_end;
    if (newline == nullptr) break;
    ++p;  // the LF
    if (overflowed_) {
      ++counts_.bad_length;
    } else {
      switch (ParseLine(line_.data(), line_.data() + line_size_)) {
        case LineResult::kFrame:
          ++counts_.frames;
          on_frame(frame_);
          break;
        case LineResult::kBadValue:
          ++counts_.bad_value;
          break;
        case LineResult::kBlank:
          break;
      }
    }
    Reset();
  }
}

CsvDecoder::LineResult CsvDecoder::ParseLine(const char* p, const char* end) {
  const int taxels = config_.rows * config_.cols;
  bool want_time = config_.device_time_column;
  int values = 0;
  p = SkipSpace(p, end);
  if (p == end) return LineResult::kBlank;
  while (p < end) {
    if (*p == ',') return LineResult::kBadValue;  // an empty field
    const char* token = p;
    while (p < end && !IsSeparator(*p)) ++p;
    if (want_time) {
      if (!ParseTicks(token, p, frame_.device_time_ticks)) return LineResult::kBadValue;
      want_time = false;
    } else {
      if (values == taxels) return LineResult::kBadValue;  // too many values
      if (!ParseValue(token, p, frame_.values[static_cast<std::size_t>(values)])) {
        return LineResult::kBadValue;
      }
      ++values;
    }
    p = SkipSpace(p, end);
    if (p < end && *p == ',') p = SkipSpace(p + 1, end);  // at the end: a trailing comma
  }
  return values == taxels && !want_time ? LineResult::kFrame : LineResult::kBadValue;
}

}  // namespace vtp::serial
