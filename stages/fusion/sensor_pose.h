#pragma once
/// @file
/// SensorPose: the kinematics' pose X_WS of a tactile sensor frame S in the world W, an
/// in-process payload for VisualServo and PointCloud (wire type vtp.v1.SensorPose,
/// schemas/fusion_payloads_convert.h).
///
/// The sensor frame S is the frame ContactSet positions are in: origin at the centre of
/// taxel (0, 0), x along columns, y along rows, z = x × y the outward surface normal
/// (pointing from the sensor into what it touches). A contact at (x_m, y_m) on a flat
/// sensor is the point p_c^s = (x_m, y_m, 0) of S.

#include <cstdint>
#include <string_view>

#include "pipeline/fixed_string.h"
#include "stages/vision/vision_types.h"

namespace vtp {

struct SensorPose {
  static constexpr std::string_view kTypeName = "SensorPose";
  std::uint32_t sensor_id = 0;
  FixedString<32> frame;  ///< the sensor frame S, e.g. "left_sensor"
  FixedString<32> base;   ///< the world frame W, e.g. "world"
  bool valid = true;      ///< false: the kinematics has no pose (the fields hold the last)
  Pose3 X_WS;             ///< sensor in the world
};

}  // namespace vtp
