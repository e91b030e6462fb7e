#include "stages/serial/crc.h"

#include <array>

#include "record/crc32c.h"

namespace vtp::serial {
namespace {

using Tables = std::array<std::array<std::uint16_t, 256>, 8>;

/// The MSB-first table of poly 0x1021: T[i] = (i << 8) shifted through 8 steps.
constexpr std::array<std::uint16_t, 256> MsbFirstCcittTable() {
  std::array<std::uint16_t, 256> t{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned c = i << 8;
    for (int k = 0; k < 8; ++k) c = (c & 0x8000u) ? ((c << 1) ^ 0x1021u) : (c << 1);
    t[i] = static_cast<std::uint16_t>(c & 0xFFFFu);
  }
  return t;
}

// Both updates are linear over GF(2), so eight bytes fold into one XOR of eight
// lookups: tables[k][x] is byte x followed by k zero bytes (from crc 0). The crc enters
// as an XOR onto the first two bytes (low byte first for the LSB-first update, high
// byte first for the MSB-first one).

constexpr std::uint16_t DsaconStep(std::uint16_t c, std::uint8_t b,
                                   const std::array<std::uint16_t, 256>& t) {
  return static_cast<std::uint16_t>(t[(c ^ b) & 0xFFu] ^ (c >> 8));
}

constexpr std::uint16_t CcittStep(std::uint16_t c, std::uint8_t b,
                                  const std::array<std::uint16_t, 256>& t) {
  return static_cast<std::uint16_t>((c << 8) ^ t[((c >> 8) ^ b) & 0xFFu]);
}

template <bool kLsbFirst>
constexpr Tables SlicingTables() {
  const auto t = MsbFirstCcittTable();
  Tables s{};
  for (unsigned x = 0; x < 256; ++x) {
    std::uint16_t c = kLsbFirst ? DsaconStep(0, static_cast<std::uint8_t>(x), t)
                                : CcittStep(0, static_cast<std::uint8_t>(x), t);
    s[0][x] = c;
    for (int k = 1; k < 8; ++k) {
      c = kLsbFirst ? DsaconStep(c, 0, t) : CcittStep(c, 0, t);
      s[static_cast<std::size_t>(k)][x] = c;
    }
  }
  return s;
}

constexpr Tables kDsaconTables = SlicingTables<true>();
constexpr Tables kCcittTables = SlicingTables<false>();

template <bool kLsbFirst>
std::uint16_t Slice8(std::uint16_t crc, std::span<const std::uint8_t> bytes, const Tables& s) {
  const std::uint8_t* p = bytes.data();
  std::size_t n = bytes.size();
  while (n >= 8) {
    const auto first = static_cast<std::uint8_t>(kLsbFirst ? crc : crc >> 8);
    const auto second = static_cast<std::uint8_t>(kLsbFirst ? crc >> 8 : crc);
    crc =
        static_cast<std::uint16_t>(s[7][p[0] ^ first] ^ s[6][p[1] ^ second] ^ s[5][p[2]] ^
                                   s[4][p[3]] ^ s[3][p[4]] ^ s[2][p[5]] ^ s[1][p[6]] ^ s[0][p[7]]);
    p += 8;
    n -= 8;
  }
  for (; n > 0; --n, ++p) {
    crc = kLsbFirst ? static_cast<std::uint16_t>(s[0][(crc ^ *p) & 0xFFu] ^ (crc >> 8))
                    : static_cast<std::uint16_t>((crc << 8) ^ s[0][((crc >> 8) ^ *p) & 0xFFu]);
  }
  return crc;
}

}  // namespace

std::uint16_t Crc16Dsacon(std::uint16_t crc, std::span<const std::uint8_t> bytes) {
  return Slice8<true>(crc, bytes, kDsaconTables);
}

std::uint16_t Crc16CcittFalse(std::uint16_t crc, std::span<const std::uint8_t> bytes) {
  return Slice8<false>(crc, bytes, kCcittTables);
}

std::uint32_t Crc32c(std::uint32_t crc, std::span<const std::uint8_t> bytes) {
  return record::Crc32c(crc, bytes.data(), bytes.size());
}

}  // namespace vtp::serial
