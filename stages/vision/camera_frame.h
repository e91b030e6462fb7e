#pragma once
/// @file
/// CameraFrame: one image of one camera as it travels through the rings. The pixels are
/// a PooledImage (no allocation per frame; copies share the pixels), the intrinsics
/// travel with it so that a consumer needs no side channel to know the camera.

#include <cstdint>
#include <string_view>

#include "pipeline/fixed_string.h"
#include "stages/vision/camera_model.h"
#include "stages/vision/image_pool.h"

namespace vtp {

struct CameraFrame {
  static constexpr std::string_view kTypeName = "CameraFrame";
  std::uint32_t camera_id = 0;  ///< the source's camera_id parameter (stereo: left, left + 1)
  std::int64_t capture_ns = 0;  ///< exposure time on the graph clock (CameraSim: the render time)
  std::int64_t index = 0;       ///< frame number from the source, 0-based, gaps = drops
  /// The camera's intrinsics; intrinsics.name identifies them. valid() is false when the
  /// source does not know them (a VideoSource without a camera file).
  CameraModel intrinsics;
  PooledImage image;  ///< 8-bit grey or BGR (image.channels())
};

}  // namespace vtp
