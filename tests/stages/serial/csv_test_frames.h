#pragma once
/// @file
/// Csv frames for the SerialTactile tests: frame `index` carries its index in its first
/// two values and a pattern derived from it in the others, so a test checks which frame
/// arrived and that every value is the one sent.

#include <charconv>
#include <cstdint>
#include <string>

#include "stages/tactile/tactile_frame.h"

namespace vtp::serial::testing {

inline float CsvTestValue(std::uint32_t index, int taxel) {
  if (taxel == 0) return static_cast<float>(index % 4096);
  if (taxel == 1) return static_cast<float>(index / 4096);
  return static_cast<float>((index * 7 + static_cast<std::uint32_t>(taxel) * 13) % 4096);
}

/// "v0,v1,...\r\n" (prefixed with "ticks," when ticks >= 0).
inline std::string CsvTestFrame(std::uint32_t index, int taxels, std::int64_t ticks = -1) {
  std::string line;
  line.reserve(static_cast<std::size_t>(taxels) * 5 + 24);
  char number[24];
  if (ticks >= 0) {
    line.append(number, std::to_chars(number, number + sizeof number, ticks).ptr);
    line += ',';
  }
  for (int k = 0; k < taxels; ++k) {
    const auto v = static_cast<int>(CsvTestValue(index, k));
    line.append(number, std::to_chars(number, number + sizeof number, v).ptr);
    if (k + 1 < taxels) line += ',';
  }
  line += "\r\n";
  return line;
}

/// Which frame `f` is, or -1 when a value differs from what that frame was sent with.
inline std::int64_t CsvTestFrameIndex(const TactileFrame& f) {
  if (f.size() < 2) return -1;
  const auto index = static_cast<std::uint32_t>(f.values[0] + 4096 * f.values[1]);
  for (int k = 0; k < f.size(); ++k) {
    if (f.values[static_cast<std::size_t>(k)] != CsvTestValue(index, k)) return -1;
  }
  return index;
}

}  // namespace vtp::serial::testing
