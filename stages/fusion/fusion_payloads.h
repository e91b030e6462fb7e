#pragma once
/// @file
/// In-process payloads of the fusion stages besides fusion_types.h's Twist and
/// FusionState: a pose of one frame in another (the sensor pose X_WS from kinematics or a
/// plant) and the tactile servo's status. Wire types vtp.v1.FramePose and
/// vtp.v1.TactileServoStatus (schemas/fusion_payloads_convert.h).

#include <cstdint>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pipeline/fixed_string.h"

namespace vtp {

/// X_AB: the pose of frame `body` (B) in frame `base` (A), metres.
struct FramePose {
  static constexpr std::string_view kTypeName = "FramePose";
  FixedString<32> base;
  FixedString<32> body;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();

  Eigen::Isometry3d ToIsometry() const {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = rotation.normalized().toRotationMatrix();
    X.translation() = translation_m;
    return X;
  }
};

/// One step of TactileServo.
struct TactileServoStatus {
  static constexpr std::string_view kTypeName = "TactileServoStatus";
  bool in_contact = false;
  bool pid_reset = false;  ///< contact made, lost or changed: the PID restarted
  bool saturated = false;  ///< a PID channel or a twist limit clamped
  std::int32_t contact_id = -1;
  Eigen::Vector4d error = Eigen::Vector4d::Zero();    ///< Δf = f − f*: m, m, N, rad
  Eigen::Vector4d command = Eigen::Vector4d::Zero();  ///< u = PID(Δf)
  double error_norm = 0;                              ///< ‖Δf‖ (mixed units, as the paper)
};

}  // namespace vtp
