#include "stages/camera_sim/scene_trajectory.h"

#include <cmath>

namespace vtp {

bool ParseTrajectory(std::string_view name, TrajectoryKind* out) {
  if (name == "static") {
    *out = TrajectoryKind::kStatic;
  } else if (name == "linear") {
    *out = TrajectoryKind::kLinear;
  } else if (name == "circular") {
    *out = TrajectoryKind::kCircular;
  } else if (name == "sinusoidal") {
    *out = TrajectoryKind::kSinusoidal;
  } else {
    return false;
  }
  return true;
}

Eigen::Matrix3d FacingRotation(double roll_rad, double pitch_rad, double yaw_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d TrajectoryPose(const TrajectoryParams& p, double t_s, bool facing) {
  TrajectoryKind kind = TrajectoryKind::kStatic;
  ParseTrajectory(p.motion, &kind);
  Eigen::Vector3d position(p.x_m, p.y_m, p.z_m);
  Eigen::Vector3d angles(p.roll_rad, p.pitch_rad, p.yaw_rad);
  const Eigen::Vector3d rates(p.roll_rate_rad_s, p.pitch_rate_rad_s, p.yaw_rate_rad_s);
  const double omega = p.period_s > 0 ? 2 * M_PI / p.period_s : 0;
  switch (kind) {
    case TrajectoryKind::kStatic:
      break;
    case TrajectoryKind::kLinear:
      position += Eigen::Vector3d(p.velocity_x_m_s, p.velocity_y_m_s, p.velocity_z_m_s) * t_s;
      angles += rates * t_s;
      break;
    case TrajectoryKind::kCircular:
      position += p.radius_m * Eigen::Vector3d(std::cos(omega * t_s) - 1, std::sin(omega * t_s), 0);
      angles += rates * t_s;
      break;
    case TrajectoryKind::kSinusoidal: {
      const double s = std::sin(omega * t_s);
      position += Eigen::Vector3d(p.amplitude_x_m, p.amplitude_y_m, p.amplitude_z_m) * s;
      angles +=
          Eigen::Vector3d(p.amplitude_roll_rad, p.amplitude_pitch_rad, p.amplitude_yaw_rad) * s;
      break;
    }
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = FacingRotation(angles.x(), angles.y(), angles.z());
  if (!facing) X.linear() = X.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
  X.translation() = position;
  return X;
}

}  // namespace vtp
