#pragma once
/// @file
/// The checksums of SerialTactile's binary protocols, each extendable over pieces:
/// F(F(init, a), b) == F(init, a ‖ b). None applies a final XOR, so the value returned
/// is the one to compare with the wire (take `init` to start a packet).
///
/// - Crc16Dsacon: the CRC-16 of the Weiss Robotics DSACON32m (SCHUNK SDHLibrary
///   crc.h/cCRC_DSACON32m, the same in RobWork's DSACON32 driver): the MSB-first
///   CCITT table (poly 0x1021: T[1] = 0x1021) applied in the LSB-first update
///   crc = T[(crc ^ byte) & 0xFF] ^ (crc >> 8), init 0xFFFF, no final XOR. Not a
///   catalogued CRC model; "123456789" gives 0x6EB4.
/// - Crc16CcittFalse: CRC-16/CCITT-FALSE (poly 0x1021 MSB-first, init 0xFFFF, no final
///   XOR); "123456789" gives 0x29B1.
/// - Crc32c: CRC-32C (Castagnoli) as .vtlog uses it (vtp::record::Crc32c, SSE4.2 where
///   the CPU has it); standard init 0 with the usual pre/post inversion inside, so
///   Crc32c(0, "123456789") == 0xE3069283.
/// The 16-bit ones are slicing-by-8 (8 bytes per step, 8 tables built at compile time).

#include <cstddef>
#include <cstdint>
#include <span>

namespace vtp::serial {

inline constexpr std::uint16_t kCrc16DsaconInit = 0xFFFF;
inline constexpr std::uint16_t kCrc16CcittFalseInit = 0xFFFF;

std::uint16_t Crc16Dsacon(std::uint16_t crc, std::span<const std::uint8_t> bytes);
std::uint16_t Crc16CcittFalse(std::uint16_t crc, std::span<const std::uint8_t> bytes);
std::uint32_t Crc32c(std::uint32_t crc, std::span<const std::uint8_t> bytes);

}  // namespace vtp::serial
