#pragma once
/// @file
/// Payloads of the closed-loop plant (PlantSim, stages/plant/plant_sim.h): the gripper
/// command it reads, the ground truth it publishes and the sensor poses the kinematics
/// give. Fixed capacity; poses in monogram notation (docs/design.md).

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "pipeline/fixed_string.h"
#include "stages/fusion/sensor_pose.h"  // SensorPose: X_WS of each fingertip sensor
#include "stages/vision/vision_types.h"

namespace vtp {

/// The gripper's velocity command: the rate of change of the opening (the distance
/// between the two finger pads), m/s; positive opens, negative closes. The grasp
/// supervisor's v_gripper = (v1 − v2)/2 per finger becomes 2·v_gripper here.
struct PlantCommand {
  static constexpr std::string_view kTypeName = "PlantCommand";
  double v_gripper_m_s = 0;
};

/// Where the object is: standing on its mount, held by the grasp, or sliding in it.
enum class PlantObjectState : std::uint8_t { kOnMount, kHeld, kSliding };

/// One finger's contact with the object, exactly.
struct PlantContactTruth {
  bool in_contact = false;
  double penetration_m = 0;   ///< analytic overlap of pad and object surface (≥ 0)
  double normal_force_n = 0;  ///< contact_stiffness_n_m × penetration_m
  /// Contact centre on the sensor surface, metres from the centre of taxel (0, 0): x
  /// along columns (arc length on a cylindrical fingertip), y along rows (ContactTruth's
  /// frame).
  double x_m = 0;
  double y_m = 0;
  double orientation_rad = 0;  ///< line contact's axis from +x, folded into (−π/2, π/2]
  double line_length_m = 0;    ///< length of the line contact on the pad
  double area_m2 = 0;          ///< on-sensor area, tactile truth of the last rendered frame
  bool slipping = false;
  double wall_deflection_m = 0;  ///< cup: how far its wall gives under this finger
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();  ///< contact centre in W
  Eigen::Vector3d normal_W = Eigen::Vector3d::Zero();    ///< unit, from the pad into the object
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();     ///< finger on object: normal + friction
};

/// The plant's state after one step.
struct PlantTruth {
  static constexpr std::string_view kTypeName = "PlantTruth";
  double time_s = 0;
  Pose3 X_WT;  ///< tool frame, midway between the finger pads
  Pose3 X_WO;  ///< object frame: on the axis, at mid-height
  double opening_m = 0;
  PlantObjectState object_state = PlantObjectState::kOnMount;
  double object_mass_kg = 0;  ///< including added mass
  bool crushed = false;       ///< cup: a wall deflected beyond cup_crush_deflection_m (latched)
  std::array<PlantContactTruth, 2> contacts{};  ///< [0] left finger, [1] right finger
  /// Tared reading of the 6-axis F/T sensor under the mount, in the world-aligned mount
  /// frame M: the wrench the object puts on the mount less the object's resting weight.
  /// On the mount it equals the fingers' wrench on the object about M.
  Eigen::Vector3d ft_force_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d ft_torque_n_m = Eigen::Vector3d::Zero();
};

}  // namespace vtp
