#pragma once
/// @file
/// In-process payloads of the vision path that leave the process (schemas/vtp): marker
/// poses and tracked patches. Fixed capacity, no allocation in a ring. Camera images
/// travel as pooled buffers (stages/vision/image_pool.h). Poses follow the monogram
/// notation (docs/design.md): X_CO is the pose of the object frame O in the camera frame C.

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pipeline/fixed_string.h"

namespace vtp {

/// A rigid transform X_AB: rotation of B in A and the origin of B in A, metres.
struct Pose3 {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();

  Eigen::Isometry3d ToIsometry() const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = rotation.toRotationMatrix();
    t.translation() = translation_m;
    return t;
  }
  static Pose3 FromIsometry(const Eigen::Isometry3d& t) {
    Pose3 p;
    p.rotation = Eigen::Quaterniond(t.linear()).normalized();
    p.translation_m = t.translation();
    return p;
  }
};

/// One fiducial marker seen in one image.
struct MarkerObservation {
  std::int32_t id = 0;
  /// Corners in pixels, OpenCV's order (top-left, top-right, bottom-right, bottom-left
  /// of the marker as printed) and pixel convention (centre of the top-left pixel = 0, 0).
  std::array<Eigen::Vector2f, 4> corners_px{};
  Pose3 X_CM;                        ///< marker pose in the camera frame
  double reprojection_error_px = 0;  ///< RMS over the four corners
};

/// The pose of one object from the markers on it, in one camera frame (MarkerPose).
struct MarkerPose {
  static constexpr std::string_view kTypeName = "MarkerPose";
  static constexpr int kMaxMarkers = 16;
  std::uint32_t camera_id = 0;
  FixedString<32> object;  ///< object frame name, e.g. "tube"
  bool valid = false;      ///< false: no usable marker this frame (pose fields hold the last)
  Pose3 X_CO;              ///< object in the camera frame
  bool has_world = false;  ///< X_WO is set (the stage was given X_WC)
  Pose3 X_WO;              ///< object in the world frame
  double reprojection_error_px = 0;  ///< RMS over all corners used
  bool tracking = false;             ///< found in a predicted region, not the full frame
  std::int32_t marker_count = 0;
  std::array<MarkerObservation, kMaxMarkers> markers{};
};

/// Warp models of the SSD tracker, by number of parameters.
enum class WarpKind : std::uint8_t {
  kTranslation,  ///< 2: tx, ty
  kSimilarity,   ///< 4: translation, rotation, scale
  kAffine,       ///< 6
  kHomography,   ///< 8
};

/// Patches tracked in one camera frame (SsdTracker).
struct TrackedPatches {
  static constexpr std::string_view kTypeName = "TrackedPatches";
  static constexpr int kMaxPatches = 8;
  struct Patch {
    FixedString<32> name;
    WarpKind warp = WarpKind::kTranslation;
    /// Warp parameters, the first n of them used (n by `warp`); the warp maps template
    /// coordinates (origin at the template's top-left pixel) into the image.
    std::array<double, 8> parameters{};
    Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  ///< template centre in the image
    double residual = 0;  ///< RMS grey-level residual per pixel (0..255 scale)
    bool converged = false;
    bool reacquired = false;  ///< found again by exhaustive local search this frame
    std::int32_t iterations = 0;
  };
  std::uint32_t camera_id = 0;
  std::int32_t count = 0;
  std::array<Patch, kMaxPatches> patches{};
};

}  // namespace vtp
