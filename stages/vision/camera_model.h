#pragma once
/// @file
/// A pinhole camera with OpenCV's radial-tangential distortion (k1, k2, p1, p2, k3),
/// read from OpenCV's calibration YAML or ROS's camera_info YAML.
///
/// Conventions (OpenCV's): the camera frame C has x right, y down, z along the optical
/// axis; a point p_C projects to the normalized (x, y) = (X/Z, Y/Z), is distorted
///   r² = x² + y²,  radial = 1 + k1 r² + k2 r⁴ + k3 r⁶
///   x_d = x·radial + 2 p1 x y + p2 (r² + 2x²),  y_d = y·radial + p1 (r² + 2y²) + 2 p2 x y
/// and lands at u = fx·x_d + cx, v = fy·y_d + cy, in pixels with the centre of the
/// top-left pixel at (0, 0). The struct is fixed-size so that a CameraFrame carries it.
///
/// The YAML is what cv::FileStorage writes for cv::calibrateCamera results:
///   camera_matrix: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [fx, 0, cx, 0, fy, cy, 0, 0,
///   1]} distortion_coefficients: !!opencv-matrix {rows: 5, cols: 1, dt: d, data: [k1, k2, p1, p2,
///   k3]} image_width: 640      # optional image_height: 480     # optional

#include <array>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "pipeline/fixed_string.h"

namespace vtp {

struct CameraModel {
  FixedString<32> name;  ///< intrinsics name (file stem, or a stage's camera name)
  int width = 0;         ///< image size in pixels; 0 when the file does not say
  int height = 0;
  double fx = 0, fy = 0;               ///< focal lengths, pixels
  double cx = 0, cy = 0;               ///< principal point, pixels
  double skew = 0;                     ///< camera_matrix(0, 1), almost always 0
  std::array<double, 5> distortion{};  ///< k1, k2, p1, p2, k3

  /// fx, fy > 0 and finite.
  bool valid() const;
  bool has_distortion() const;

  /// Pinhole with no distortion: focal length f_px, principal point at the image centre
  /// ((width − 1) / 2, (height − 1) / 2).
  static CameraModel Pinhole(int width, int height, double f_px, std::string_view name = "");

  /// Normalized (undistorted) image coordinates → distorted normalized coordinates.
  Eigen::Vector2d Distort(const Eigen::Vector2d& xy) const;
  /// Inverse of Distort by fixed-point iteration, as cv::undistortPoints does.
  Eigen::Vector2d Undistort(const Eigen::Vector2d& xy_distorted) const;
  /// Pixel of a point in the camera frame (with distortion). Z must be > 0; false if not.
  bool Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv) const;
  Eigen::Vector2d Project(const Eigen::Vector3d& p_C) const;  ///< Z > 0 assumed
  /// Normalized undistorted coordinates (x, y) of a pixel: the ray (x, y, 1).
  Eigen::Vector2d PixelToNormalized(const Eigen::Vector2d& uv) const;
  /// 2×3 derivative of Project w.r.t. p_C, with distortion ignored (pinhole Jacobian).
  Eigen::Matrix<double, 2, 3> ProjectionJacobian(const Eigen::Vector3d& p_C) const;

  Eigen::Matrix3d K() const;
  /// 3×3 CV_64F camera matrix and 1×5 CV_64F distortion, as OpenCV functions take them.
  cv::Mat CameraMatrix() const;
  cv::Mat DistortionCoefficients() const;
};

/// Reads an OpenCV calibration YAML (or XML/JSON: whatever cv::FileStorage reads) or a ROS
/// camera_info YAML (ros_camera_info.h), told apart by content (IsRosCameraInfo).
/// The name is the file's stem unless `name` is given.
/// @throws ConfigError naming the file and the missing or malformed key (field
///         "camera_matrix", "distortion_coefficients", ... or "" for an unreadable file).
CameraModel LoadCameraModel(const std::string& path, std::string_view name = "");

/// Writes the same form (camera_matrix, distortion_coefficients, image_width, image_height).
/// @throws ConfigError when the file cannot be written.
void SaveCameraModel(const CameraModel& model, const std::string& path);

}  // namespace vtp
