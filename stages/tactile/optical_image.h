#pragma once
/// @file
/// GreyImage: an 8-bit grey camera frame as an in-process payload.
///
/// The pixels live in a fixed std::array inside the payload, so a frame moves through a
/// ring without allocating. The price is copies: Emit copies the payload into a Message,
/// the ring placement-constructs its slot from it, and Read moves it out again (a move of
/// a std::array is a copy), so each consumer costs about three copies of kMaxPixels bytes
/// whatever the image's real size: fine at tactile-camera rates (≤ 1 kHz); the cost is in
/// optical_three_axis.md ("Image copies").

#include <array>
#include <cstdint>
#include <string_view>

namespace vtp {

struct GreyImage {
  static constexpr std::string_view kTypeName = "GreyImage";
  /// Capacity: 320 × 240 pixels, in any shape (240 × 320 fits as well).
  static constexpr int kMaxPixels = 320 * 240;

  std::uint32_t camera_id = 0;
  std::int32_t width = 0;   ///< columns, x
  std::int32_t height = 0;  ///< rows, y
  /// Row-major, stride `width`; pixel (x, y) has its centre at image coordinates (x, y).
  std::array<std::uint8_t, kMaxPixels> pixels{};

  /// Whether width × height is positive and fits in the buffer.
  bool HasValidSize() const {
    return width > 0 && height > 0 &&
           static_cast<std::int64_t>(width) * height <= static_cast<std::int64_t>(kMaxPixels);
  }
  int size() const { return width * height; }
  std::uint8_t& at(int x, int y) { return pixels[static_cast<std::size_t>(y * width + x)]; }
  std::uint8_t at(int x, int y) const { return pixels[static_cast<std::size_t>(y * width + x)]; }
};

}  // namespace vtp
