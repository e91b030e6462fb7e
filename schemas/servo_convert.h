#pragma once
/// @file
/// The image servo's status and events (stages/vision/servo_types.h) to and from their
/// protobuf messages (schemas/vtp/vision.proto). Same contract as vision_convert.h:
/// ToProto sets everything but `header`; FromProto checks first and returns false with
/// the reason, leaving `out` untouched.

#include <string>

#include "stages/vision/servo_types.h"
#include "vtp/vision.pb.h"

namespace vtp {

/// error_px and depth_m exactly 2 entries (one per camera); every number finite.
void ToProto(const ServoStatus& in, v1::ServoStatus* out);
bool FromProto(const v1::ServoStatus& in, ServoStatus* out, std::string* why = nullptr);

/// A known kind; numbers finite.
void ToProto(const ServoEvent& in, v1::ServoEvent* out);
bool FromProto(const v1::ServoEvent& in, ServoEvent* out, std::string* why = nullptr);

}  // namespace vtp
