#include "stages/plant/plant_command.h"

#include <Eigen/Geometry>

namespace vtp {

Eigen::Isometry3d PublishedSensorPose(const PlantModel& plant, int finger) {
  const PlantParams& p = plant.params();
  const double x = plant.fingertip() == FingertipShape::kFlat ? 0.5 * (p.cols - 1) * p.pitch_m : 0;
  const double y = 0.5 * (p.rows - 1) * p.pitch_m;
  return plant.X_WS(finger) * Eigen::Translation3d(-x, -y, 0);
}

bool AddBodyTwist(const PlantModel& plant, std::string_view body, const Eigen::Vector3d& v_W,
                  const Eigen::Vector3d& w_W, ToolCommand& command) {
  Eigen::Vector3d p_body_W;
  if (body.empty() || body == "tool") {
    p_body_W = plant.X_WT().translation();
  } else if (body == "sensor_left") {
    p_body_W = PublishedSensorPose(plant, PlantModel::kLeft).translation();
  } else if (body == "sensor_right") {
    p_body_W = PublishedSensorPose(plant, PlantModel::kRight).translation();
  } else {
    return false;
  }
  const Eigen::Vector3d p_T_W = plant.X_WT().translation();
  command.v_WT_W_m_s += v_W + w_W.cross(p_T_W - p_body_W);
  command.w_WT_W_rad_s += w_W;
  return true;
}

void AddGraspCommand(const PlantModel& plant, const GripperCommand& grasp, ToolCommand& command) {
  if (grasp.stop) return;
  const Eigen::Isometry3d X_WT = plant.X_WT();
  const Eigen::Vector3d a_W = -X_WT.linear().col(1);
  command.v_WT_W_m_s += (grasp.approach_speed_m_s + grasp.v_tool_m_s) * a_W;
  command.opening_rate_m_s += 2 * grasp.v_gripper_m_s;
  if (grasp.roll_rad_s != 0) {
    const PlantContactTruth& c = plant.truth().contacts[PlantModel::kLeft];
    const Eigen::Vector3d pivot_W = c.in_contact ? c.position_W : X_WT.translation();
    // −y_S: rolling the fingertip this way round the object moves the contact toward +x_S.
    const Eigen::Vector3d axis_W = -plant.X_WS(PlantModel::kLeft).linear().col(1);
    const Eigen::Vector3d w_W = grasp.roll_rad_s * axis_W;
    command.v_WT_W_m_s += w_W.cross(X_WT.translation() - pivot_W);
    command.w_WT_W_rad_s += w_W;
  }
}

}  // namespace vtp
