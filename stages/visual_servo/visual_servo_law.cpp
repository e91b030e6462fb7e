#include "stages/visual_servo/visual_servo_law.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vtp {

namespace {

/// Scales v down to |v| ≤ limit; true when it did.
bool Limit(Eigen::Vector3d& v, double limit) {
  const double n = v.norm();
  if (n <= limit || n == 0) return false;
  v *= limit / n;
  return true;
}

void ApplyLimits(VisualServoCommand& c, const VisualServoGains& g) {
  const bool a = Limit(c.v_W_m_s, g.max_speed_m_s);
  const bool b = Limit(c.w_W_rad_s, g.max_angular_speed_rad_s);
  c.speed_limited = a || b;
}

/// v_W with its component along the sensor normal removed: the tangent-plane mask
/// diag(1,1,0) applied in S.
Eigen::Vector3d Tangential(const Eigen::Isometry3d& X_WS, const Eigen::Vector3d& v_W) {
  const Eigen::Matrix3d& R_WS = X_WS.linear();
  Eigen::Vector3d v_S = R_WS.transpose() * v_W;
  v_S.z() = 0;
  return R_WS * v_S;
}

}  // namespace

Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

Eigen::Vector3d SlerpAngularVelocity(const Eigen::Vector3d& n_from, const Eigen::Vector3d& n_to,
                                     double gain_per_s) {
  const Eigen::Vector3d a = n_from.normalized();
  const Eigen::Vector3d b = n_to.normalized();
  const Eigen::Vector3d cross = a.cross(b);
  const double s = cross.norm();
  const double c = std::clamp(a.dot(b), -1.0, 1.0);
  const double theta = std::atan2(s, c);
  if (theta < 1e-12) return Eigen::Vector3d::Zero();
  Eigen::Vector3d axis;
  if (s > 1e-9) {
    axis = cross / s;
  } else {  // antiparallel: any axis perpendicular to a turns it onto b
    axis = a.unitOrthogonal();
  }
  return gain_per_s * theta * axis;
}

VisualServoCommand ApproachTwist(const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& X_WS,
                                 const ApproachTarget& target, const VisualServoGains& gains) {
  VisualServoCommand c;
  const Eigen::Vector3d p_s = X_WS.translation();
  const Eigen::Vector3d p_target_W = X_WO * target.p_target_O_m;
  const Eigen::Vector3d n_s = X_WS.linear().col(2);
  Eigen::Vector3d n_des = X_WO.linear() * target.direction_O;
  if (n_des.norm() < 1e-12) n_des = p_target_W - p_s;  // line of sight
  if (n_des.norm() < 1e-12) n_des = n_s;               // already there: keep the normal
  n_des.normalize();
  const Eigen::Vector3d p_o = p_target_W - target.standoff_m * n_des;
  const Eigen::Vector3d e = p_o - p_s;
  c.position_error_m = e.norm();
  c.angle_error_rad = std::acos(std::clamp(n_s.dot(n_des), -1.0, 1.0));
  c.v_W_m_s = gains.position_gain_per_s * e;
  c.w_W_rad_s = SlerpAngularVelocity(n_s, n_des, gains.orientation_gain_per_s);
  ApplyLimits(c, gains);
  return c;
}

VisualServoCommand MaintainAdjustTwist(const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& X_WS,
                                       const Eigen::Vector3d& p_c_S_m,
                                       const Eigen::Vector3d& p_c_O_desired_m,
                                       const VisualServoGains& gains,
                                       const Eigen::Vector3d& feedforward_W_m_s) {
  VisualServoCommand c;
  const Eigen::Vector3d e_W = X_WO * p_c_O_desired_m - X_WS * p_c_S_m;
  const Eigen::Vector3d e_tangent_W = Tangential(X_WS, e_W);
  c.position_error_m = e_tangent_W.norm();
  c.v_W_m_s = gains.position_gain_per_s * e_tangent_W + Tangential(X_WS, feedforward_W_m_s);
  ApplyLimits(c, gains);
  return c;
}

VisualServoCommand InHandTwist(const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& X_WS,
                               const Eigen::Vector3d& p_c_S_m, const Eigen::Vector3d& p_c_O_m,
                               const Eigen::Isometry3d& X_WO_desired,
                               const VisualServoGains& gains) {
  VisualServoCommand c;
  const Eigen::Vector3d p_c_W = X_WS * p_c_S_m;
  const Eigen::Vector3d p_c_W_desired = X_WO_desired * p_c_O_m;  // T_wo·T_oo'·p_c^o
  const Eigen::Vector3d e = p_c_W_desired - p_c_W;
  const Eigen::Vector3d rot = RotationLog(X_WO_desired.linear() * X_WO.linear().transpose());
  c.position_error_m = e.norm();
  c.angle_error_rad = rot.norm();
  Eigen::Vector3d v_c = gains.position_gain_per_s * e;
  Eigen::Vector3d w = gains.orientation_gain_per_s * rot;
  // Limit at the contact, then move the twist to the sensor origin, so the held object's
  // contact keeps the commanded direction.
  const bool a = Limit(v_c, gains.max_speed_m_s);
  const bool b = Limit(w, gains.max_angular_speed_rad_s);
  c.w_W_rad_s = w;
  c.v_W_m_s = v_c + w.cross(X_WS.translation() - p_c_W);
  c.speed_limited = a || b;
  return c;
}

ExplorationProfile::Sample ExplorationProfile::At(double t_s) const {
  Sample s;
  const double travelled = speed_m_s * std::max(t_s, 0.0);
  if (length_m > 0) {  // triangle wave over [0, length]
    const double phase = std::fmod(travelled, 2 * length_m);
    const bool forward = phase < length_m;
    s.xi_m = forward ? phase : 2 * length_m - phase;
    s.xi_dot_m_s = forward ? speed_m_s : -speed_m_s;
  } else {
    s.xi_m = travelled;
    s.xi_dot_m_s = speed_m_s;
  }
  const double k = 2 * std::numbers::pi / pitch_m;
  s.eta_m = amplitude_m * std::sin(k * travelled);
  s.eta_dot_m_s = amplitude_m * k * speed_m_s * std::cos(k * travelled);
  return s;
}

Eigen::Vector3d ExplorationPath::PointAt(double t_s) const {
  const ExplorationProfile::Sample s = profile.At(t_s);
  return start_O_m + u_O * s.xi_m + w_O * s.eta_m;
}

Eigen::Vector3d ExplorationPath::VelocityAt(double t_s) const {
  const ExplorationProfile::Sample s = profile.At(t_s);
  return u_O * s.xi_dot_m_s + w_O * s.eta_dot_m_s;
}

VisualServoCommand ExploreTwist(const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& X_WS,
                                const Eigen::Vector3d& p_c_S_m, const ExplorationPath& path,
                                double t_s, const VisualServoGains& gains) {
  return MaintainAdjustTwist(X_WO, X_WS, p_c_S_m, path.PointAt(t_s), gains,
                             X_WO.linear() * path.VelocityAt(t_s));
}

}  // namespace vtp
