#pragma once
/// @file
/// A DSACON32m byte-stream writer for tests (the decoder's tests, the pty tests of
/// SerialTactile), written from SDHLibrary's protocol description independently of
/// stages/serial: its own bit-at-a-time CRC, its own RLE. Header-only.
///
/// Packet: 0xAA 0xAA 0xAA, id, size u16 LE, payload, CRC-16 u16 LE (only when size >
/// 0) over id, size and payload. Full frame (id 0): timestamp u32 LE (ms), flags (bit 0
/// RLE), texels of all matrices in order; plain: u16 LE each; RLE: u16 LE units, value
/// in bits 0–11, run length (1–15 here) in bits 12–15.

#include <cstdint>
#include <random>
#include <vector>

namespace vtp::serial::test {

/// The DSACON32m CRC from its definition: the MSB-first CCITT table entry (poly
/// 0x1021) of (crc ^ byte) & 0xFF, XORed with crc >> 8; starts at 0xFFFF.
inline std::uint16_t DsaconReferenceCrc(const std::vector<std::uint8_t>& bytes, std::size_t from,
                                        std::size_t to) {
  std::uint16_t crc = 0xFFFF;
  for (std::size_t i = from; i < to; ++i) {
    unsigned entry = ((crc ^ bytes[i]) & 0xFFu) << 8;
    for (int k = 0; k < 8; ++k) entry = (entry & 0x8000u) ? (entry << 1) ^ 0x1021u : entry << 1;
    crc = static_cast<std::uint16_t>((entry & 0xFFFFu) ^ (crc >> 8));
  }
  return crc;
}

inline std::vector<std::uint8_t> DsaconEncodePacket(std::uint8_t id,
                                                    const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> out = {0xAA, 0xAA, 0xAA, id};
  out.push_back(static_cast<std::uint8_t>(payload.size() & 0xFF));
  out.push_back(static_cast<std::uint8_t>(payload.size() >> 8));
  out.insert(out.end(), payload.begin(), payload.end());
  if (!payload.empty()) {
    const std::uint16_t crc = DsaconReferenceCrc(out, 3, out.size());
    out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
    out.push_back(static_cast<std::uint8_t>(crc >> 8));
  }
  return out;
}

/// RLE units for `texels`: runs of equal values, at most `max_run` (≤ 15) per unit.
inline std::vector<std::uint16_t> DsaconRleUnits(const std::vector<std::uint16_t>& texels,
                                                 int max_run = 15) {
  std::vector<std::uint16_t> units;
  for (std::size_t i = 0; i < texels.size();) {
    std::size_t run = 1;
    while (i + run < texels.size() && texels[i + run] == texels[i] &&
           run < static_cast<std::size_t>(max_run)) {
      ++run;
    }
    units.push_back(static_cast<std::uint16_t>((run << 12) | (texels[i] & 0x0FFF)));
    i += run;
  }
  return units;
}

/// The payload of a full frame: timestamp, flags, then `texels` (all matrices) plain or
/// as the given RLE units.
inline std::vector<std::uint8_t> DsaconFramePayload(std::uint32_t timestamp_ms, bool rle,
                                                    const std::vector<std::uint16_t>& words) {
  std::vector<std::uint8_t> p;
  for (int k = 0; k < 4; ++k) p.push_back(static_cast<std::uint8_t>(timestamp_ms >> (8 * k)));
  p.push_back(rle ? 0x01 : 0x00);
  for (std::uint16_t w : words) {
    p.push_back(static_cast<std::uint8_t>(w & 0xFF));
    p.push_back(static_cast<std::uint8_t>(w >> 8));
  }
  return p;
}

/// A whole full-frame packet of `texels` (all matrices concatenated, row-major each).
inline std::vector<std::uint8_t> DsaconEncodeFrame(std::uint32_t timestamp_ms, bool rle,
                                                   const std::vector<std::uint16_t>& texels) {
  return DsaconEncodePacket(
      0x00, DsaconFramePayload(timestamp_ms, rle, rle ? DsaconRleUnits(texels) : texels));
}

/// Texels 0–4095 with runs (untouched areas read the same value), deterministic in `seed`.
inline std::vector<std::uint16_t> DsaconTestTexels(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint16_t> t(n);
  for (std::size_t i = 0; i < n;) {
    const std::size_t run = 1 + rng() % 24;
    const auto value = static_cast<std::uint16_t>(rng() % 3 == 0 ? 0 : rng() % 4096);
    for (std::size_t k = 0; k < run && i < n; ++k, ++i) t[i] = value;
  }
  return t;
}

}  // namespace vtp::serial::test
