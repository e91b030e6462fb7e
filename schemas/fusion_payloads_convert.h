#pragma once
/// @file
/// The fusion stages' pose and status payloads (stages/fusion/sensor_pose.h,
/// stages/fusion/fusion_payloads.h) to and from their protobuf messages
/// (schemas/vtp/fusion.proto). Same contract as fusion_convert.h: ToProto sets everything
/// but `header`; FromProto checks first and returns false with the reason, leaving `out`
/// untouched.

#include <string>

#include "stages/fusion/fusion_payloads.h"
#include "stages/fusion/sensor_pose.h"
#include "vtp/fusion.pb.h"

namespace vtp {

/// Frame names at most 31 bytes; the pose as vision_convert.h's Pose3 (unit rotation,
/// finite translation; unset rotation is the identity).
void ToProto(const SensorPose& in, v1::SensorPose* out);
bool FromProto(const v1::SensorPose& in, SensorPose* out, std::string* why = nullptr);

/// Frame names at most 31 bytes; the pose as for SensorPose.
void ToProto(const FramePose& in, v1::FramePose* out);
bool FromProto(const v1::FramePose& in, FramePose* out, std::string* why = nullptr);

/// Every number finite; contact_id >= -1.
void ToProto(const TactileServoStatus& in, v1::TactileServoStatus* out);
bool FromProto(const v1::TactileServoStatus& in, TactileServoStatus* out,
               std::string* why = nullptr);

}  // namespace vtp
