#include "stages/serial/framed_decoder.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "stages/serial/crc.h"

namespace vtp::serial {
namespace {

constexpr std::size_t kReadChunk = 4096;  // bytes taken from Feed's span per round

int IntBytes(FramedInt t) {
  switch (t) {
    case FramedInt::kNone:
      return 0;
    case FramedInt::kU8:
      return 1;
    case FramedInt::kU16:
      return 2;
    case FramedInt::kU32:
      return 4;
    case FramedInt::kU64:
      return 8;
  }
  return 0;
}

std::size_t SampleBytes(FramedSample s, int count) {
  const auto n = static_cast<std::size_t>(count);
  switch (s) {
    case FramedSample::kU8:
      return n;
    case FramedSample::kU12Packed:
      return (n + 1) / 2 * 3;
    case FramedSample::kU16:
    case FramedSample::kI16:
      return 2 * n;
    case FramedSample::kF32:
      return 4 * n;
  }
  return 0;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::string FramedLayout::Check() const {
  if (sync.empty() || sync.size() > 8) {
    return "framed: sync has " + std::to_string(sync.size()) + " bytes, want 1 to 8";
  }
  if (sequence == FramedInt::kU64) return "framed: sequence must be none, u8, u16 or u32";
  if (timestamp == FramedInt::kU8 || timestamp == FramedInt::kU16) {
    return "framed: timestamp must be none, u32 or u64";
  }
  if (timestamp != FramedInt::kNone && !(ticks_per_s > 0 && std::isfinite(ticks_per_s))) {
    return "framed: a timestamp needs ticks_per_s > 0";
  }
  if (count == FramedInt::kU32 || count == FramedInt::kU64) {
    return "framed: count must be none, u8 or u16";
  }
  if (rows < 1) return "framed: rows must be >= 1";
  if (cols < 0 || (cols == 0 && count == FramedInt::kNone)) {
    return "framed: cols must be >= 1 (or 0 with a count field)";
  }
  if (static_cast<long long>(rows) * std::max(cols, 1) > kMaxDecodedTaxels) {
    return "framed: rows × cols = " + std::to_string(static_cast<long long>(rows) * cols) +
           " exceeds " + std::to_string(kMaxDecodedTaxels) + " taxels";
  }
  return "";
}

std::size_t FramedLayout::MaxFrameBytes() const {
  const int taxels = cols > 0 ? rows * cols : kMaxDecodedTaxels;
  const int crc_bytes = crc == FramedCrc::kNone ? 0 : crc == FramedCrc::kCrc32c ? 4 : 2;
  return sync.size() +
         static_cast<std::size_t>(IntBytes(sequence) + IntBytes(timestamp) + IntBytes(count) +
                                  crc_bytes) +
         SampleBytes(sample, taxels);
}

bool ParseHexBytes(std::string_view text, std::vector<std::uint8_t>* out) {
  out->clear();
  int high = -1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == ' ' || c == ',' || c == ':') continue;
    if (c == '0' && i + 1 < text.size() && (text[i + 1] == 'x' || text[i + 1] == 'X') && high < 0) {
      ++i;
      continue;
    }
    const int d = HexDigit(c);
    if (d < 0) return false;
    if (high < 0) {
      high = d;
    } else {
      out->push_back(static_cast<std::uint8_t>(high << 4 | d));
      high = -1;
    }
  }
  return high < 0 && !out->empty();
}

bool ParseFramedInt(std::string_view name, FramedInt* out) {
  static constexpr std::pair<std::string_view, FramedInt> kNames[] = {{"none", FramedInt::kNone},
                                                                      {"u8", FramedInt::kU8},
                                                                      {"u16", FramedInt::kU16},
                                                                      {"u32", FramedInt::kU32},
                                                                      {"u64", FramedInt::kU64}};
  for (const auto& [n, v] : kNames) {
    if (name == n) return *out = v, true;
  }
  return false;
}

bool ParseFramedSample(std::string_view name, FramedSample* out) {
  static constexpr std::pair<std::string_view, FramedSample> kNames[] = {
      {"u8", FramedSample::kU8},
      {"u12", FramedSample::kU12Packed},
      {"u16", FramedSample::kU16},
      {"i16", FramedSample::kI16},
      {"f32", FramedSample::kF32}};
  for (const auto& [n, v] : kNames) {
    if (name == n) return *out = v, true;
  }
  return false;
}

bool ParseFramedCrc(std::string_view name, FramedCrc* out) {
  static constexpr std::pair<std::string_view, FramedCrc> kNames[] = {
      {"none", FramedCrc::kNone},
      {"crc16", FramedCrc::kCrc16CcittFalse},
      {"crc16-ccitt-false", FramedCrc::kCrc16CcittFalse},
      {"crc32c", FramedCrc::kCrc32c}};
  for (const auto& [n, v] : kNames) {
    if (name == n) return *out = v, true;
  }
  return false;
}

FramedDecoder::FramedDecoder(FramedLayout layout) : layout_(std::move(layout)) {
  if (const std::string error = layout_.Check(); !error.empty()) {
    throw std::invalid_argument(error);
  }
  seq_bytes_ = IntBytes(layout_.sequence);
  time_bytes_ = IntBytes(layout_.timestamp);
  count_bytes_ = IntBytes(layout_.count);
  crc_bytes_ = layout_.crc == FramedCrc::kNone ? 0 : layout_.crc == FramedCrc::kCrc32c ? 4 : 2;
  header_bytes_ =
      layout_.sync.size() + static_cast<std::size_t>(seq_bytes_ + time_bytes_ + count_bytes_);
  buf_.reserve(layout_.MaxFrameBytes() + kReadChunk);
  frame_.has_sequence = seq_bytes_ > 0;
  frame_.has_device_time = time_bytes_ > 0;
}

std::uint64_t FramedDecoder::ReadInt(const std::uint8_t* p, int bytes) const {
  std::uint64_t v = 0;
  if (layout_.big_endian) {
    for (int i = 0; i < bytes; ++i) v = v << 8 | p[i];
  } else {
    for (int i = bytes - 1; i >= 0; --i) v = v << 8 | p[i];
  }
  return v;
}

void FramedDecoder::Feed(std::span<const std::uint8_t> bytes, const OnFrame& on_frame) {
  const std::uint8_t* sync = layout_.sync.data();
  const std::size_t sync_n = layout_.sync.size();
  while (!bytes.empty()) {
    const std::size_t take = std::min(bytes.size(), buf_.capacity() - buf_.size());
    buf_.insert(buf_.end(), bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(take));
    bytes = bytes.subspan(take);
    std::size_t pos = 0;
    while (pos < buf_.size()) {
      const std::uint8_t* base = buf_.data();
      const std::size_t n = buf_.size();
      std::size_t at = pos;
      bool found = false;
      while (at < n) {
        const void* hit = std::memchr(base + at, sync[0], n - at);
        if (hit == nullptr) {
          at = n;
          break;
        }
        at = static_cast<std::size_t>(static_cast<const std::uint8_t*>(hit) - base);
        const std::size_t have = std::min(sync_n, n - at);
        if (std::memcmp(base + at, sync, have) == 0) {
          found = have == sync_n;
          break;  // a sync, or the start of one at the end
        }
        ++at;
      }
      counts_.garbage_bytes += at - pos;
      pos = at;
      if (!found) break;
      const std::size_t used = TryFrame(on_frame, pos);
      if (used == 0) break;  // incomplete: wait for more bytes
      pos += used;
    }
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos));
  }
}

std::size_t FramedDecoder::TryFrame(const OnFrame& on_frame, std::size_t pos) {
  const std::size_t avail = buf_.size() - pos;
  if (avail < header_bytes_) return 0;
  const std::uint8_t* p = buf_.data() + pos;
  const std::uint8_t* field = p + layout_.sync.size();
  int rows = layout_.rows;
  int cols = layout_.cols;
  if (count_bytes_ > 0) {
    const auto count = ReadInt(field + seq_bytes_ + time_bytes_, count_bytes_);
    if (cols > 0 ? count != static_cast<std::uint64_t>(rows * cols)
                 : (count == 0 || count > static_cast<std::uint64_t>(kMaxDecodedTaxels) ||
                    count % static_cast<std::uint64_t>(rows) != 0)) {
      ++counts_.bad_length;
      return 1;
    }
    cols = static_cast<int>(count) / rows;
  }
  const std::size_t body = header_bytes_ + SampleBytes(layout_.sample, rows * cols);
  const std::size_t total = body + static_cast<std::size_t>(crc_bytes_);
  if (avail < total) return 0;
  if (crc_bytes_ > 0) {
    const std::size_t from = layout_.crc_covers_sync ? 0 : layout_.sync.size();
    const auto covered = std::span(p + from, body - from);
    const std::uint64_t want = layout_.crc == FramedCrc::kCrc32c
                                   ? Crc32c(0, covered)
                                   : Crc16CcittFalse(kCrc16CcittFalseInit, covered);
    if (ReadInt(p + body, crc_bytes_) != want) {
      ++counts_.bad_checksum;
      return 1;
    }
  }
  if (!UnpackSamples(p + header_bytes_, rows * cols)) {
    ++counts_.bad_value;
    return 1;
  }
  frame_.rows = rows;
  frame_.cols = cols;
  if (seq_bytes_ > 0) frame_.sequence = ReadInt(field, seq_bytes_);
  if (time_bytes_ > 0) frame_.device_time_ticks = ReadInt(field + seq_bytes_, time_bytes_);
  ++counts_.frames;
  on_frame(frame_);
  return total;
}

bool FramedDecoder::UnpackSamples(const std::uint8_t* p, int count) {
  float* out = frame_.values.data();
  const auto n = static_cast<std::size_t>(count);
  const bool be = layout_.big_endian;
  switch (layout_.sample) {
    case FramedSample::kU8:
      for (std::size_t i = 0; i < n; ++i) out[i] = p[i];
      return true;
    case FramedSample::kU12Packed:
      for (std::size_t i = 0; i < n; i += 2, p += 3) {
        const std::uint32_t word =
            be ? (std::uint32_t{p[0]} << 16 | std::uint32_t{p[1]} << 8 | p[2])
               : (std::uint32_t{p[2]} << 16 | std::uint32_t{p[1]} << 8 | p[0]);
        // Little endian: a is the low 12 bits; big endian: a is the high 12 bits.
        out[i] = static_cast<float>(be ? word >> 12 : word & 0xFFFu);
        if (i + 1 < n) out[i + 1] = static_cast<float>(be ? word & 0xFFFu : word >> 12);
      }
      return true;
    case FramedSample::kU16:
    case FramedSample::kI16: {
      const bool is_signed = layout_.sample == FramedSample::kI16;
      for (std::size_t i = 0; i < n; ++i, p += 2) {
        const auto u = static_cast<std::uint16_t>(be ? (p[0] << 8 | p[1]) : (p[1] << 8 | p[0]));
        out[i] =
            is_signed ? static_cast<float>(static_cast<std::int16_t>(u)) : static_cast<float>(u);
      }
      return true;
    }
    case FramedSample::kF32: {
      bool finite = true;
      for (std::size_t i = 0; i < n; ++i, p += 4) {
        const std::uint32_t u = be ? (std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 |
                                      std::uint32_t{p[2]} << 8 | p[3])
                                   : (std::uint32_t{p[3]} << 24 | std::uint32_t{p[2]} << 16 |
                                      std::uint32_t{p[1]} << 8 | p[0]);
        finite &= (u & 0x7F800000u) != 0x7F800000u;
        out[i] = std::bit_cast<float>(u);
      }
      return finite;
    }
  }
  return false;
}

}  // namespace vtp::serial
