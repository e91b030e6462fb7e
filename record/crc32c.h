#pragma once
/// @file
/// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), the checksum of .vtlog
/// headers and records. It uses the SSE4.2 crc32 instruction where the CPU has it and
/// a slicing-by-8 table otherwise; both give the same value.

#include <cstddef>
#include <cstdint>

namespace vtp::record {

/// Extends `crc` (the value returned for the bytes before; 0 to start) over `n` bytes.
/// Crc32c(Crc32c(0, a), b) == Crc32c(0, a ‖ b).
std::uint32_t Crc32c(std::uint32_t crc, const void* data, std::size_t n);

}  // namespace vtp::record
