#pragma once
/// @file
/// A `framed` byte-stream writer for tests (the decoder's tests, the pty tests of
/// SerialTactile): builds frames for a FramedLayout as framed_decoder.h documents the
/// wire, with its own bit-at-a-time CRCs (nothing of stages/serial's code). Header-only.

#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>

#include "stages/serial/framed_decoder.h"

namespace vtp::serial::test {

inline std::uint16_t CcittFalseReferenceCrc(const std::uint8_t* p, std::size_t n) {
  std::uint16_t crc = 0xFFFF;
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ (p[i] << 8));
    for (int k = 0; k < 8; ++k) {
      crc = static_cast<std::uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
    }
  }
  return crc;
}

inline std::uint32_t Crc32cReferenceCrc(const std::uint8_t* p, std::size_t n) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc & 1u) ? (crc >> 1) ^ 0x82F63B78u : crc >> 1;
  }
  return ~crc;
}

inline int FramedTestIntBytes(FramedInt t) {
  return t == FramedInt::kU8    ? 1
         : t == FramedInt::kU16 ? 2
         : t == FramedInt::kU32 ? 4
         : t == FramedInt::kU64 ? 8
                                : 0;
}

inline void FramedPutInt(std::vector<std::uint8_t>& out, std::uint64_t v, int bytes, bool big) {
  for (int i = 0; i < bytes; ++i) {
    const int shift = 8 * (big ? bytes - 1 - i : i);
    out.push_back(static_cast<std::uint8_t>(v >> shift));
  }
}

/// One frame of `layout` with these samples (row-major; u8/u12/u16/i16 values as
/// integers). `count_field` < 0 writes samples.size() into the count field.
inline std::vector<std::uint8_t> FramedEncode(const FramedLayout& layout, std::uint64_t sequence,
                                              std::uint64_t timestamp,
                                              const std::vector<double>& samples,
                                              long count_field = -1) {
  const bool big = layout.big_endian;
  std::vector<std::uint8_t> out(layout.sync.begin(), layout.sync.end());
  FramedPutInt(out, sequence, FramedTestIntBytes(layout.sequence), big);
  FramedPutInt(out, timestamp, FramedTestIntBytes(layout.timestamp), big);
  FramedPutInt(out, count_field < 0 ? samples.size() : static_cast<std::uint64_t>(count_field),
               FramedTestIntBytes(layout.count), big);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    switch (layout.sample) {
      case FramedSample::kU8:
        out.push_back(static_cast<std::uint8_t>(samples[i]));
        break;
      case FramedSample::kU16:
      case FramedSample::kI16:
        FramedPutInt(out, static_cast<std::uint16_t>(static_cast<std::int32_t>(samples[i])), 2,
                     big);
        break;
      case FramedSample::kF32:
        FramedPutInt(out, std::bit_cast<std::uint32_t>(static_cast<float>(samples[i])), 4, big);
        break;
      case FramedSample::kU12Packed: {
        if (i % 2 == 1) break;  // written with its pair
        const auto a = static_cast<std::uint32_t>(samples[i]) & 0xFFFu;
        const auto b =
            i + 1 < samples.size() ? static_cast<std::uint32_t>(samples[i + 1]) & 0xFFFu : 0u;
        // Little endian: the 24-bit word a | b << 12, low byte first; big endian: the
        // word a << 12 | b, high byte first.
        FramedPutInt(out, big ? (a << 12 | b) : (a | b << 12), 3, big);
        break;
      }
    }
  }
  const std::size_t from = layout.crc_covers_sync ? 0 : layout.sync.size();
  if (layout.crc == FramedCrc::kCrc16CcittFalse) {
    FramedPutInt(out, CcittFalseReferenceCrc(out.data() + from, out.size() - from), 2, big);
  } else if (layout.crc == FramedCrc::kCrc32c) {
    FramedPutInt(out, Crc32cReferenceCrc(out.data() + from, out.size() - from), 4, big);
  }
  return out;
}

}  // namespace vtp::serial::test
