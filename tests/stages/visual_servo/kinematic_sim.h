#pragma once
/// @file
/// A kinematic frame integrated under a twist V_WS_W (the plant the visual servo tests
/// close the loop through): p += v·dt, R = exp([ω]·dt)·R.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vtp::testing {

inline void Integrate(Eigen::Isometry3d& X_WS, const Eigen::Vector3d& v_W,
                      const Eigen::Vector3d& w_W, double dt_s) {
  X_WS.translation() += v_W * dt_s;
  const double angle = w_W.norm() * dt_s;
  if (angle > 0) {
    X_WS.linear() = (Eigen::AngleAxisd(angle, w_W.normalized()).toRotationMatrix() * X_WS.linear());
  }
  // Keep R orthonormal over thousands of steps.
  X_WS.linear() = Eigen::Quaterniond(X_WS.linear()).normalized().toRotationMatrix();
}

template <class Rotation>
Eigen::Isometry3d MakePose(const Eigen::Vector3d& t, const Rotation& r) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = r.toRotationMatrix();
  X.translation() = t;
  return X;
}

}  // namespace vtp::testing
