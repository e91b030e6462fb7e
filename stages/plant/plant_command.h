#pragma once
/// @file
/// What PlantSim makes of its command inputs: the tool twist and opening rate that one
/// PlantModel::Step applies, composed from a twist of any of the gripper's frames and the
/// grasp supervisor's GripperCommand.

#include <string_view>

#include <Eigen/Core>

#include "stages/plant/plant_model.h"
#include "stages/supervisor/grasp_types.h"

namespace vtp {

/// One step's command of the tool T: V_WT_W and the opening rate (m/s, > 0 opens).
struct ToolCommand {
  Eigen::Vector3d v_WT_W_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_WT_W_rad_s = Eigen::Vector3d::Zero();
  double opening_rate_m_s = 0;
};

/// X_WS of finger `finger` as PlantSim publishes it (SensorPose's convention, the frame
/// ContactSet positions are in): on a flat pad the origin is the centre of taxel (0, 0),
/// i.e. the model's array-centre frame shifted by −((cols−1)/2, (rows−1)/2)·pitch; on a
/// cylindrical fingertip x is arc length, which no rigid frame carries, so only y is
/// shifted and x stays at the centre column.
Eigen::Isometry3d PublishedSensorPose(const PlantModel& plant, int finger);

/// Adds the twist of the rigidly attached frame `body` — "" or "tool" (T itself),
/// "sensor_left" or "sensor_right" (S of that finger as published: the linear part is the
/// velocity of PublishedSensorPose's origin) — both parts in W, as the equivalent tool twist
/// v_T = v_S + ω × (p_T − p_S). False for another frame name (nothing added).
bool AddBodyTwist(const PlantModel& plant, std::string_view body, const Eigen::Vector3d& v_W,
                  const Eigen::Vector3d& w_W, ToolCommand& command);

/// Adds the grasp supervisor's command (grasp_types.h). Finger 1 is the left finger
/// (sensor_id 0), so the grasp axis a (finger 1 → finger 2) is −y_T:
///  - the tool moves at (approach_speed_m_s + v_tool_m_s) along a;
///  - the opening changes at 2·v_gripper_m_s (each fingertip moves at v_gripper_m_s);
///  - roll_rad_s turns the tool about the fingertip's cylinder axis (−y_S of the left
///    sensor, = −z_T) through the left finger's contact point (the tool origin without
///    contact); positive roll moves that contact toward +x_S, increasing φ (measured:
///    the supervisor's roll = −gain·φ then drives φ to 0);
///  - `stop` adds nothing; the re-push vector is already in v_gripper_m_s (ignored).
void AddGraspCommand(const PlantModel& plant, const GripperCommand& grasp, ToolCommand& command);

}  // namespace vtp
