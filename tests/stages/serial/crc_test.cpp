#include "stages/serial/crc.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <span>
#include <string_view>
#include <vector>

namespace vtp::serial {
namespace {

std::span<const std::uint8_t> Bytes(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// Bit-at-a-time references, from the definitions (no tables).
std::uint16_t CcittFalseBitwise(std::span<const std::uint8_t> data) {
  std::uint16_t crc = 0xFFFF;
  for (std::uint8_t b : data) {
    crc ^= static_cast<std::uint16_t>(b << 8);
    for (int k = 0; k < 8; ++k) {
      crc = (crc & 0x8000) ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021)
                           : static_cast<std::uint16_t>(crc << 1);
    }
  }
  return crc;
}

/// The DSACON32m update with its table entry computed on the spot.
std::uint16_t DsaconBitwise(std::span<const std::uint8_t> data) {
  std::uint16_t crc = 0xFFFF;
  for (std::uint8_t b : data) {
    unsigned t = ((crc ^ b) & 0xFFu) << 8;
    for (int k = 0; k < 8; ++k) t = (t & 0x8000u) ? ((t << 1) ^ 0x1021u) : (t << 1);
    crc = static_cast<std::uint16_t>((t & 0xFFFFu) ^ (crc >> 8));
  }
  return crc;
}

TEST(CrcTest, CheckValues) {
  EXPECT_EQ(Crc16CcittFalse(kCrc16CcittFalseInit, Bytes("123456789")), 0x29B1);
  EXPECT_EQ(Crc32c(0, Bytes("123456789")), 0xE3069283u);
  EXPECT_EQ(Crc16Dsacon(kCrc16DsaconInit, Bytes("123456789")), 0x6EB4);
  EXPECT_EQ(Crc16Dsacon(kCrc16DsaconInit, {}), 0xFFFF);
}

TEST(CrcTest, DsaconTableIsTheCcittOne) {
  // The first entries of CRC_TABLE_CCITT16 as the DSACON32m drivers list it: crc 0 and
  // one byte i gives table[i].
  const std::uint16_t table[] = {0x0000, 0x1021, 0x2042, 0x3063, 0x4084, 0x50A5,
                                 0x60C6, 0x70E7, 0x8108, 0x9129, 0xA14A, 0xB16B};
  for (std::uint8_t i = 0; i < 12; ++i) {
    const std::uint8_t byte[] = {i};
    EXPECT_EQ(Crc16Dsacon(0, byte), table[i]) << int(i);
  }
  const std::uint8_t b16[] = {16};
  EXPECT_EQ(Crc16Dsacon(0, b16), 0x1231);
}

TEST(CrcTest, SlicedEqualsBitwiseAndExtendsOverPieces) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> data(1031);
  for (auto& b : data) b = static_cast<std::uint8_t>(rng());
  for (std::size_t n : {0u, 1u, 7u, 8u, 9u, 15u, 16u, 17u, 100u, 1031u}) {
    const auto d = std::span<const std::uint8_t>(data).first(n);
    EXPECT_EQ(Crc16CcittFalse(0xFFFF, d), CcittFalseBitwise(d)) << n;
    EXPECT_EQ(Crc16Dsacon(0xFFFF, d), DsaconBitwise(d)) << n;
    for (std::size_t cut : {std::size_t{0}, n / 3, n}) {
      EXPECT_EQ(Crc16Dsacon(Crc16Dsacon(0xFFFF, d.first(cut)), d.subspan(cut)),
                Crc16Dsacon(0xFFFF, d));
      EXPECT_EQ(Crc16CcittFalse(Crc16CcittFalse(0xFFFF, d.first(cut)), d.subspan(cut)),
                Crc16CcittFalse(0xFFFF, d));
      EXPECT_EQ(Crc32c(Crc32c(0, d.first(cut)), d.subspan(cut)), Crc32c(0, d));
    }
  }
}

}  // namespace
}  // namespace vtp::serial
