#pragma once
/// @file
/// A stereo rig and a closed point loop for the image servo tests: a 3-D point moved by
/// the commanded twist each step, seen by the "true" cameras, servoed by a law that may
/// hold a different (miscalibrated) camera model.

#include <algorithm>
#include <array>
#include <cstdint>

#include <Eigen/Geometry>

#include "stages/image_servo/image_servo_law.h"

namespace vtp::testing {

/// A camera at `eye` looking at `target`, image y down, world z up (x right, z forward).
inline ServoCamera LookAtCamera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                double f_px = 600) {
  ServoCamera c;
  c.fx_px = c.fy_px = f_px;
  c.cx_px = 320;
  c.cy_px = 240;
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  c.X_WC.setIdentity();
  c.X_WC.linear().col(0) = x;
  c.X_WC.linear().col(1) = y;
  c.X_WC.linear().col(2) = z;
  c.X_WC.translation() = eye;
  return c;
}

/// Two 640×480, f = 600 px cameras 0.6 m from the origin, about 65° apart.
inline std::array<ServoCamera, 2> StereoRig() {
  return {LookAtCamera(Eigen::Vector3d(0.45, -0.3, 0.3), Eigen::Vector3d::Zero()),
          LookAtCamera(Eigen::Vector3d(0.45, 0.3, 0.3), Eigen::Vector3d::Zero())};
}

struct LoopResult {
  int converged_step = -1;  ///< step at which `converged` fired, -1 never
  int converged_events = 0;
  int resumed_events = 0;
  int speed_limited_steps = 0;
  double speed_at_converged_m_s = 0;  ///< largest axis speed when it fired
  double max_speed_m_s = 0;
  std::array<double, 2> converged_camera_error_px{};  ///< when it fired
  std::array<double, 2> final_camera_error_px{};      ///< measured with the true cameras
  double final_distance_m = 0;                        ///< |P − target| at the end
};

/// Servoes point `start` to `target` at 1/dt_s Hz for at most max_steps, then 30 steps
/// more after convergence (to see that it stays converged).
inline LoopResult RunPointLoop(const std::array<ServoCamera, 2>& truth,
                               const std::array<ServoCamera, 2>& model,
                               const ImageServoLawParams& params, Eigen::Vector3d p_W,
                               const Eigen::Vector3d& target_W, double dt_s = 1.0 / 30,
                               int max_steps = 900, double hold_s = 0.2) {
  ImageServoLaw law(params, model);
  ConvergenceMonitor monitor(0.0005, hold_s);
  LoopResult r;
  StereoPoints pts;
  for (int i = 0; i < 2; ++i) pts.target_px[i] = ProjectPoint(truth[i], target_W);
  int last_step = max_steps;
  for (int step = 0; step < last_step; ++step) {
    for (int i = 0; i < 2; ++i) pts.robot_px[i] = ProjectPoint(truth[i], p_W);
    const ImageServoCommand cmd = law.Compute(pts);
    const auto t_ns = static_cast<std::int64_t>(step * dt_s * 1e9);
    switch (monitor.Update(cmd.v_W_m_s, cmd.valid, t_ns)) {
      case ConvergenceMonitor::Transition::kConverged:
        if (r.converged_step < 0) {
          r.converged_step = step;
          r.speed_at_converged_m_s = cmd.v_W_m_s.cwiseAbs().maxCoeff();
          r.converged_camera_error_px = cmd.camera_error_px;
          last_step = std::min(max_steps, step + 30);
        }
        ++r.converged_events;
        break;
      case ConvergenceMonitor::Transition::kResumed:
        ++r.resumed_events;
        break;
      case ConvergenceMonitor::Transition::kNone:
        break;
    }
    r.speed_limited_steps += cmd.speed_limited ? 1 : 0;
    r.max_speed_m_s = std::max(r.max_speed_m_s, cmd.v_W_m_s.norm());
    p_W += cmd.v_W_m_s * dt_s;
  }
  for (int i = 0; i < 2; ++i) {
    r.final_camera_error_px[i] = (ProjectPoint(truth[i], p_W) - pts.target_px[i]).norm();
  }
  r.final_distance_m = (p_W - target_W).norm();
  return r;
}

}  // namespace vtp::testing
