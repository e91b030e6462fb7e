#include "stages/serial/dsacon32m_decoder.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "stages/serial/crc.h"

namespace vtp::serial {
namespace {

constexpr std::uint8_t kPreamble = 0xAA;
constexpr std::size_t kHeader = 6;        // preamble, id, size
constexpr std::size_t kReadChunk = 4096;  // bytes taken from Feed's span per round
constexpr int kMaxTexelValue = 4095;

std::uint16_t U16Le(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

}  // namespace

int Dsacon32mConfig::TotalTexels() const {
  int n = 0;
  for (const auto& m : matrices) n += m.rows * m.cols;
  return n;
}

std::string Dsacon32mConfig::Check() const {
  if (matrices.empty() || matrices.size() > static_cast<std::size_t>(kMaxMatrices)) {
    return "dsacon32m: " + std::to_string(matrices.size()) + " matrices, want 1 to " +
           std::to_string(kMaxMatrices);
  }
  for (std::size_t i = 0; i < matrices.size(); ++i) {
    const auto& m = matrices[i];
    if (m.rows < 1 || m.cols < 1 || static_cast<long long>(m.rows) * m.cols > kMaxDecodedTaxels) {
      return "dsacon32m: matrix " + std::to_string(i) + " is " + std::to_string(m.rows) + " × " +
             std::to_string(m.cols) +
             ", want rows, cols >= 1 and rows × cols <= " + std::to_string(kMaxDecodedTaxels);
    }
  }
  return "";
}

std::vector<std::uint8_t> Dsacon32mPacket(std::uint8_t id,
                                          const std::vector<std::uint8_t>& payload) {
  const auto size = static_cast<std::uint16_t>(payload.size());
  std::vector<std::uint8_t> p(kHeader + payload.size() + (size > 0 ? 2 : 0));
  p[0] = p[1] = p[2] = kPreamble;
  p[3] = id;
  p[4] = static_cast<std::uint8_t>(size & 0xFF);
  p[5] = static_cast<std::uint8_t>(size >> 8);
  std::copy(payload.begin(), payload.end(), p.begin() + kHeader);
  if (size > 0) {
    const std::uint16_t crc = Crc16Dsacon(kCrc16DsaconInit, std::span(p).subspan(3, size + 3u));
    p[kHeader + size] = static_cast<std::uint8_t>(crc & 0xFF);
    p[kHeader + size + 1] = static_cast<std::uint8_t>(crc >> 8);
  }
  return p;
}

Dsacon32mDecoder::Dsacon32mDecoder(Dsacon32mConfig config) : config_(std::move(config)) {
  if (const std::string error = config_.Check(); !error.empty()) {
    throw std::invalid_argument(error);
  }
  total_texels_ = config_.TotalTexels();
  max_payload_ = std::max(5 + 2 * total_texels_, kMinPayloadLimit);
  buf_.reserve(kHeader + static_cast<std::size_t>(max_payload_) + 2 + kReadChunk);
  texels_.resize(static_cast<std::size_t>(total_texels_));
  frame_.has_device_time = true;
}

void Dsacon32mDecoder::Reset() { buf_.clear(); }

std::vector<std::uint8_t> Dsacon32mDecoder::StartCommand() const {
  const std::uint8_t flags = kFlagAcquire | (config_.rle ? kFlagRle : 0);
  return Dsacon32mPacket(kConfigureAcquisitionId,
                         {flags, static_cast<std::uint8_t>(config_.framerate & 0xFF),
                          static_cast<std::uint8_t>(config_.framerate >> 8)});
}

std::vector<std::uint8_t> Dsacon32mDecoder::StopCommand() const {
  return Dsacon32mPacket(kConfigureAcquisitionId, {config_.rle ? kFlagRle : std::uint8_t{0}, 0, 0});
}

void Dsacon32mDecoder::Feed(std::span<const std::uint8_t> bytes, const OnFrame& on_frame) {
  while (!bytes.empty()) {
    const std::size_t take = std::min(bytes.size(), buf_.capacity() - buf_.size());
    buf_.insert(buf_.end(), bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(take));
    bytes = bytes.subspan(take);
    std::size_t pos = 0;
    while (pos < buf_.size()) {
      // Find the preamble; keep a partial one (1–2 trailing 0xAA) for the next round.
      const std::uint8_t* base = buf_.data();
      const std::size_t n = buf_.size();
      std::size_t at = pos;
      bool found = false;
      while (at < n) {
        const void* hit = std::memchr(base + at, kPreamble, n - at);
        if (hit == nullptr) {
          at = n;
          break;
        }
        at = static_cast<std::size_t>(static_cast<const std::uint8_t*>(hit) - base);
        if (at + 1 < n && base[at + 1] != kPreamble) {
          at += 2;
          continue;
        }
        if (at + 2 < n && base[at + 2] != kPreamble) {
          at += 3;
          continue;
        }
        found = at + 2 < n;
        break;  // a preamble, or a partial one at the end
      }
      counts_.garbage_bytes += at - pos;
      pos = at;
      if (!found) break;
      const std::size_t used = TryPacket(on_frame, pos);
      if (used == 0) break;  // incomplete: wait for more bytes
      pos += used;
    }
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos));
  }
}

std::size_t Dsacon32mDecoder::TryPacket(const OnFrame& on_frame, std::size_t pos) {
  const std::size_t avail = buf_.size() - pos;
  if (avail < kHeader) return 0;
  const std::uint8_t* p = buf_.data() + pos;
  const std::uint8_t id = p[3];
  const std::size_t size = U16Le(p + 4);
  if (size > static_cast<std::size_t>(max_payload_)) {
    ++counts_.bad_length;
    return 1;
  }
  const std::size_t total = kHeader + size + (size > 0 ? 2 : 0);
  if (avail < total) return 0;
  if (size == 0) {
    if (id == kFullFrameId) {
      ++counts_.bad_length;
      return 1;
    }
    ++counts_.other_packets;
    return total;
  }
  const std::uint16_t crc = Crc16Dsacon(kCrc16DsaconInit, std::span(p + 3, size + 3));
  if (crc != U16Le(p + kHeader + size)) {
    ++counts_.bad_checksum;
    return 1;
  }
  if (id != kFullFrameId) {
    ++counts_.other_packets;
    return total;
  }
  HandleFrame(std::span(p + kHeader, size), on_frame);
  return total;
}

void Dsacon32mDecoder::HandleFrame(std::span<const std::uint8_t> payload, const OnFrame& on_frame) {
  if (payload.size() < 5) {
    ++counts_.bad_length;
    return;
  }
  const std::uint32_t timestamp = static_cast<std::uint32_t>(payload[0]) |
                                  (static_cast<std::uint32_t>(payload[1]) << 8) |
                                  (static_cast<std::uint32_t>(payload[2]) << 16) |
                                  (static_cast<std::uint32_t>(payload[3]) << 24);
  const bool rle = (payload[4] & kFlagRle) != 0;
  const auto data = payload.subspan(5);
  if (!(rle ? UnpackRle(data) : UnpackPlain(data))) return;
  frame_.device_time_ticks = timestamp;
  std::size_t offset = 0;
  for (std::size_t m = 0; m < config_.matrices.size(); ++m) {
    const auto& size = config_.matrices[m];
    const auto cells = static_cast<std::size_t>(size.rows * size.cols);
    frame_.matrix = static_cast<std::uint32_t>(m);
    frame_.rows = size.rows;
    frame_.cols = size.cols;
    for (std::size_t i = 0; i < cells; ++i) frame_.values[i] = texels_[offset + i];
    offset += cells;
    ++counts_.frames;
    on_frame(frame_);
  }
}

bool Dsacon32mDecoder::UnpackPlain(std::span<const std::uint8_t> texels) {
  if (texels.size() != 2 * texels_.size()) {
    ++counts_.bad_length;
    return false;
  }
  unsigned over = 0;
  for (std::size_t i = 0; i < texels_.size(); ++i) {
    const std::uint16_t v = U16Le(texels.data() + 2 * i);
    over |= v > kMaxTexelValue;
    texels_[i] = v;
  }
  if (over != 0) {
    ++counts_.bad_value;
    return false;
  }
  return true;
}

bool Dsacon32mDecoder::UnpackRle(std::span<const std::uint8_t> units) {
  if (units.size() % 2 != 0) {
    ++counts_.bad_length;
    return false;
  }
  std::size_t j = 0;
  const std::size_t total = texels_.size();
  for (std::size_t i = 0; i < units.size(); i += 2) {
    const std::uint16_t unit = U16Le(units.data() + i);
    const std::size_t run = unit >> 12;
    if (run > total - j) {
      ++counts_.bad_value;  // more texels than the matrices hold
      return false;
    }
    std::fill_n(texels_.begin() + static_cast<std::ptrdiff_t>(j), run,
                static_cast<std::uint16_t>(unit & 0x0FFF));
    j += run;
  }
  if (j != total) {
    ++counts_.bad_value;
    return false;
  }
  return true;
}

}  // namespace vtp::serial
