#pragma once
/// @file
/// The grasp supervisor's payloads (stages/supervisor/grasp_types.h) to and from their
/// protobuf messages (schemas/vtp/grasp.proto). Same contract as fusion_convert.h:
/// ToProto sets everything but `header`; FromProto checks first and returns false with
/// the reason, leaving `out` untouched.

#include <string>

#include "stages/supervisor/grasp_types.h"
#include "vtp/grasp.pb.h"

namespace vtp {

/// A known phase; finger_closing_m_s and finger_force_n exactly 2 entries; every number
/// finite; repush_finger −1, 0 or 1.
void ToProto(const GripperCommand& in, v1::GripperCommand* out);
bool FromProto(const v1::GripperCommand& in, GripperCommand* out, std::string* why = nullptr);

/// Known phases; reason at most 63 bytes.
void ToProto(const PhaseEvent& in, v1::PhaseEvent* out);
bool FromProto(const v1::PhaseEvent& in, PhaseEvent* out, std::string* why = nullptr);

}  // namespace vtp
