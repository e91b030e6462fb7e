#pragma once
/// @file
/// Reads a ROS `camera_info` calibration YAML, the file ROS's camera_calibration package
/// (and camera_info_manager) writes:
///
///   image_width: 640
///   image_height: 480
///   camera_name: narrow_stereo
///   camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
///   distortion_model: plumb_bob          # or rational_polynomial
///   distortion_coefficients: {rows: 1, cols: 5, data: [k1, k2, p1, p2, k3]}
///   rectification_matrix: {rows: 3, cols: 3, data: [...]}
///   projection_matrix: {rows: 3, cols: 4, data: [...]}
///
/// plumb_bob is OpenCV's k1, k2, p1, p2, k3 model (CameraModel's). rational_polynomial
/// (8 coefficients) is accepted when k4..k6 are 0; equidistant (fisheye) is refused,
/// as is any other model. rectification_matrix and projection_matrix are checked
/// (3x3, 3x4, numbers) but not used: CameraModel describes the raw, unrectified image.

#include <string>
#include <string_view>

#include "stages/vision/camera_model.h"

namespace vtp {

/// True when the file's text is a ROS camera_info YAML (a top-level distortion_model,
/// projection_matrix or camera_name key, or a camera_matrix without OpenCV's `dt`),
/// false for OpenCV FileStorage files (`%YAML:1.0` header, XML, JSON) or unparsable text.
bool IsRosCameraInfo(const std::string& path);

/// The camera in a ROS camera_info YAML. The name is camera_name unless `name` is given
/// (then the file's stem when camera_name is absent).
/// @throws ConfigError naming the file and the field ("camera_matrix.data", "distortion_model",
///         ...) that is missing or malformed.
CameraModel LoadRosCameraInfo(const std::string& path, std::string_view name = "");

}  // namespace vtp
