#include "stages/image_servo/image_servo_law.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include "pipeline/params.h"

namespace vtp {

namespace {

/// Ray direction in W through ideal pixel `px`, scaled so that its camera-frame z is 1.
Eigen::Vector3d RayDirection_W(const ServoCamera& c, const Eigen::Vector2d& px) {
  const Eigen::Vector3d d_C((px.x() - c.cx_px) / c.fx_px, (px.y() - c.cy_px) / c.fy_px, 1.0);
  return c.X_WC.linear() * d_C;
}

}  // namespace

Eigen::Vector2d ProjectPoint(const ServoCamera& c, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p_C = c.X_WC.inverse() * p_W;
  return {c.fx_px * p_C.x() / p_C.z() + c.cx_px, c.fy_px * p_C.y() / p_C.z() + c.cy_px};
}

Eigen::Matrix<double, 2, 3> PointImageJacobian(const ServoCamera& c, const Eigen::Vector3d& p_C) {
  const double inv_z = 1.0 / p_C.z();
  Eigen::Matrix<double, 2, 3> L;
  L << c.fx_px * inv_z, 0, -c.fx_px * p_C.x() * inv_z * inv_z,  //
      0, c.fy_px * inv_z, -c.fy_px * p_C.y() * inv_z * inv_z;
  // ṗ_C = R_CW · v_W for a point moving with v_W in front of a fixed camera.
  return L * c.X_WC.linear().transpose();
}

bool TriangulateMidpoint(const std::array<ServoCamera, 2>& cameras,
                         const std::array<Eigen::Vector2d, 2>& px, double min_ray_angle_sin,
                         Eigen::Vector3d& p_W) {
  const Eigen::Vector3d o1 = cameras[0].X_WC.translation();
  const Eigen::Vector3d o2 = cameras[1].X_WC.translation();
  const Eigen::Vector3d d1 = RayDirection_W(cameras[0], px[0]);
  const Eigen::Vector3d d2 = RayDirection_W(cameras[1], px[1]);
  // Minimize |o1 + s1·d1 − o2 − s2·d2|² over s1, s2 (the normal equations, 2×2).
  const Eigen::Vector3d w = o1 - o2;
  const double a = d1.dot(d1), b = d1.dot(d2), c = d2.dot(d2);
  const double d = d1.dot(w), e = d2.dot(w);
  const double denom = a * c - b * b;  // |d1|²|d2|² sin²θ
  if (!(denom > min_ray_angle_sin * min_ray_angle_sin * a * c)) return false;
  const double s1 = (b * e - c * d) / denom;
  const double s2 = (a * e - b * d) / denom;
  // d_i has camera-frame z = 1, so s_i is the depth along camera i's ray.
  if (!(s1 > 0 && s2 > 0)) return false;
  p_W = 0.5 * (o1 + s1 * d1 + o2 + s2 * d2);
  return p_W.allFinite();
}

// GCC 12 at -O3 reports Eigen's fixed-size JacobiSVD singular values as maybe used
// uninitialized (they are set by compute(), which the constructor calls): a false positive.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
Eigen::Matrix<double, 3, 4> DampedPseudoInverse(const Eigen::Matrix<double, 4, 3>& J,
                                                double singular_ratio, double damping_ratio,
                                                double& sigma_min, double& sigma_max,
                                                double& damping) {
  const Eigen::JacobiSVD<Eigen::Matrix<double, 4, 3>> svd(
      J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d& s = svd.singularValues();  // descending
  sigma_max = s(0);
  sigma_min = s(2);
  const double eps = singular_ratio * sigma_max;
  const double mu_max = damping_ratio * sigma_max;
  double mu2 = 0;
  if (sigma_min < eps) {
    const double r = sigma_min / eps;
    mu2 = (1.0 - r * r) * mu_max * mu_max;
  }
  damping = std::sqrt(mu2);
  Eigen::Vector3d inv = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const double d = s(k) * s(k) + mu2;
    inv(k) = d > 0 ? s(k) / d : 0.0;
  }
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().leftCols<3>().transpose();
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

ImageServoLaw::ImageServoLaw(const ImageServoLawParams& p,
                             const std::array<ServoCamera, 2>& cameras)
    : p_(p), cameras_(cameras) {
  ValidateParams(p_);
}

ImageServoCommand ImageServoLaw::Compute(const StereoPoints& points) {
  ImageServoCommand out;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector2d e_i = points.robot_px[i] - points.target_px[i];
    out.e_px.segment<2>(2 * i) = e_i;
    out.camera_error_px[i] = e_i.norm();
  }
  out.error_norm_px = out.e_px.norm();

  // The robot point in each camera frame, from this frame's rays, a fixed depth or the
  // depths held from the last good triangulation.
  std::array<Eigen::Vector3d, 2> p_C;
  Eigen::Vector3d p_W;
  if (p_.depth_m == 0 &&
      TriangulateMidpoint(cameras_, points.robot_px, p_.min_ray_angle_sin, p_W)) {
    for (int i = 0; i < 2; ++i) {
      p_C[i] = cameras_[i].X_WC.inverse() * p_W;
      last_depth_m_[i] = p_C[i].z();
    }
    have_depth_ = p_C[0].z() > 0 && p_C[1].z() > 0;
    out.triangulated = have_depth_;
    if (!have_depth_) return out;
    out.p_W_m = p_W;
  } else {
    if (p_.depth_m == 0 && !have_depth_) return out;
    for (int i = 0; i < 2; ++i) {
      const ServoCamera& c = cameras_[i];
      const double z = p_.depth_m > 0 ? p_.depth_m : last_depth_m_[i];
      const Eigen::Vector2d& px = points.robot_px[i];
      p_C[i] =
          Eigen::Vector3d(z * (px.x() - c.cx_px) / c.fx_px, z * (px.y() - c.cy_px) / c.fy_px, z);
    }
    out.p_W_m = 0.5 * (cameras_[0].X_WC * p_C[0] + cameras_[1].X_WC * p_C[1]);
  }
  for (int i = 0; i < 2; ++i) {
    out.depth_m[i] = p_C[i].z();
    out.J.block<2, 3>(2 * i, 0) = PointImageJacobian(cameras_[i], p_C[i]);
  }
  if (!out.J.allFinite() || !out.e_px.allFinite()) return out;

  const Eigen::Matrix<double, 3, 4> J_pinv = DampedPseudoInverse(
      out.J, p_.singular_ratio, p_.damping_ratio, out.sigma_min, out.sigma_max, out.damping);
  Eigen::Vector3d v = -p_.gain_per_s * (J_pinv * out.e_px);
  const double speed = v.norm();
  if (speed > p_.max_speed_m_s) {
    v *= p_.max_speed_m_s / speed;
    out.speed_limited = true;
  }
  out.v_W_m_s = v;
  out.valid = true;
  return out;
}

ConvergenceMonitor::Transition ConvergenceMonitor::Update(const Eigen::Vector3d& v_m_s, bool valid,
                                                          std::int64_t t_ns) {
  if (!valid) {
    quiet_since_ns_ = -1;
    return Transition::kNone;
  }
  const bool quiet = v_m_s.cwiseAbs().maxCoeff() < threshold_m_s_;
  if (!quiet) {
    quiet_since_ns_ = -1;
    if (converged_) {
      converged_ = false;
      return Transition::kResumed;
    }
    return Transition::kNone;
  }
  if (converged_) return Transition::kNone;
  if (quiet_since_ns_ < 0) quiet_since_ns_ = t_ns;
  if (t_ns - quiet_since_ns_ >= hold_ns_) {
    converged_ = true;
    return Transition::kConverged;
  }
  return Transition::kNone;
}

}  // namespace vtp
