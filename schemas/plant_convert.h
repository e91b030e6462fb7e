#pragma once
/// @file
/// The closed-loop plant's command and ground truth (stages/plant/plant_types.h) to and from
/// their protobuf messages (schemas/vtp/plant.proto). Same contract as fusion_convert.h:
/// ToProto sets everything but `header`; FromProto checks first and returns false with the
/// reason, leaving `out` untouched.
///
/// plant_types.h holds plain structs over Eigen and pipeline/fixed_string.h (no PlantSim
/// code), so the schemas library converts them without linking vtp::plant_sim.

#include <string>

#include "stages/plant/plant_types.h"
#include "vtp/plant.pb.h"

namespace vtp {

/// v_gripper_m_s finite.
void ToProto(const PlantCommand& in, v1::PlantCommand* out);
bool FromProto(const v1::PlantCommand& in, PlantCommand* out, std::string* why = nullptr);

/// Exactly 2 contacts (left, right finger); a known object state; poses as
/// vision_convert.h's Pose3; every number finite.
void ToProto(const PlantTruth& in, v1::PlantTruth* out);
bool FromProto(const v1::PlantTruth& in, PlantTruth* out, std::string* why = nullptr);

}  // namespace vtp
