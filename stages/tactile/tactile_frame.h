#pragma once
/// @file
/// In-process payloads of the tactile path: plain, fixed-capacity structs, so a frame
/// moves through a ring without allocating.

#include <array>
#include <cstdint>
#include <string_view>

namespace vtp {

/// Largest array a frame holds (32 × 32 taxels).
inline constexpr int kMaxTaxels = 1024;

/// One reading of a tactile array: raw ADC counts or calibrated values, row-major.
struct TactileFrame {
  static constexpr std::string_view kTypeName = "TactileFrame";
  std::int32_t rows = 0;
  std::int32_t cols = 0;
  double pitch_m = 0;
  std::array<float, kMaxTaxels> values{};

  int size() const { return rows * cols; }
  float& at(int row, int col) { return values[static_cast<std::size_t>(row * cols + col)]; }
  float at(int row, int col) const { return values[static_cast<std::size_t>(row * cols + col)]; }
};

/// What a simulator knows to be true about the contacts on an array at one instant.
struct ContactTruth {
  static constexpr std::string_view kTypeName = "ContactTruth";
  static constexpr int kMaxContacts = 4;
  struct Contact {
    double x_m = 0;  // centroid on the sensor, from the centre of taxel (0, 0) along cols
    double y_m = 0;  // ... along rows
    double force_n = 0;
    double orientation_rad = 0;
    double area_m2 = 0;
    bool slipping = false;
  };
  std::int32_t count = 0;
  std::array<Contact, kMaxContacts> contacts{};
};

}  // namespace vtp
