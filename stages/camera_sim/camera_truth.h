#pragma once
/// @file
/// CameraTruth: CameraSim's exact ground truth for one frame of one camera.

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "pipeline/fixed_string.h"
#include "stages/vision/vision_types.h"

namespace vtp {

struct CameraTruth {
  static constexpr std::string_view kTypeName = "CameraTruth";
  static constexpr int kMaxMarkers = 2;
  static constexpr int kMaxPatches = 4;

  struct Marker {
    std::int32_t id = 0;
    double size_m = 0;  ///< side of the black square
    Pose3 X_CM;         ///< marker frame (cv::aruco's: x right, y up, z toward the viewer)
    /// The black square's corners in pixels (with distortion), cv::aruco's order:
    /// top-left, top-right, bottom-right, bottom-left of the printed marker.
    std::array<Eigen::Vector2d, 4> corners_px{};
    bool visible = false;  ///< in front of the camera and all four corners in the image
  };
  struct Patch {
    FixedString<32> name;
    double size_m = 0;
    Pose3 X_CP;                   ///< patch frame (texture top = +y, z toward the viewer)
    Eigen::Vector2d center_px{};  ///< its centre (the frame origin) in pixels
    /// Corners of the patch square, the same order as a marker's.
    std::array<Eigen::Vector2d, 4> corners_px{};
    /// Pinhole image-plane homography taking a pixel of the patch in this camera's frame 0
    /// to the same patch point in this frame (distortion ignored: exact for an
    /// undistorted camera). NaN where undefined: the patch's frame-0 view is degenerate
    /// (a patch attached to the camera, seen edge-on), and so is affine_from_first.
    Eigen::Matrix3d H_from_first = Eigen::Matrix3d::Identity();
    /// Its first-order (affine) approximation at the frame-0 centre: x ≈ A·x0 + b, as
    /// [A | b].
    Eigen::Matrix<double, 2, 3> affine_from_first = Eigen::Matrix<double, 2, 3>::Identity();
    bool visible = false;  ///< in front of the camera and all four corners in the image
  };

  std::uint32_t camera_id = 0;
  std::int64_t index = 0;  ///< the frame index it belongs to (CameraFrame::index)
  double time_s = 0;       ///< scene time of the frame
  Pose3 X_WC;              ///< the camera in the world frame W (= the left camera's frame)
  Pose3 X_CO;              ///< the object in the camera
  std::int32_t marker_count = 0;
  std::array<Marker, kMaxMarkers> markers{};
  std::int32_t patch_count = 0;
  std::array<Patch, kMaxPatches> patches{};
};

}  // namespace vtp
