#include "stages/fusion/tactile_servo_law.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

namespace vtp {

namespace {

/// Scales `v` down to norm `limit` if it is longer; true when it did.
bool LimitNorm(Eigen::Ref<Eigen::Vector3d> v, double limit) {
  const double n = v.norm();
  if (n <= limit || n == 0) return false;
  v *= limit / n;
  return true;
}

}  // namespace

Eigen::Matrix<double, 6, 4> InverseSensorJacobian(const Vector6d& s) {
  Eigen::Matrix<double, 6, 4> j = Eigen::Matrix<double, 6, 4>::Zero();
  j(0, 0) = s[0];   // vx ← Δx
  j(1, 1) = s[1];   // vy ← Δy
  j(2, 2) = -s[2];  // vz ← −ΔF  (z is the outward normal: +z presses)
  j(3, 1) = -s[3];  // ωx ← −Δy
  j(4, 0) = s[4];   // ωy ←  Δx
  j(5, 3) = s[5];   // ωz ← Δα
  return j;
}

TactileServoLaw::TactileServoLaw(const TactileServoLawParams& p)
    : p_(p), jacobian_(InverseSensorJacobian(p.jacobian_scale)) {
  FeaturePidParams pid = p_.pid;
  pid.measurement_period[3] = std::numbers::pi;  // a line's axis repeats every π
  pid_.set_params(pid);
}

void TactileServoLaw::Reset() {
  pid_.Reset();
  tracked_id_ = -1;
  last_ = {};
}

int TactileServoLaw::Select(const ContactSet& contacts) const {
  const int n = std::clamp(contacts.count, 0, ContactSet::kMaxContacts);
  int best = -1;
  for (int i = 0; i < n; ++i) {
    const ContactSet::Contact& c = contacts.contacts[static_cast<std::size_t>(i)];
    if (!(c.force_n >= p_.min_force_n) || !std::isfinite(c.x_m) || !std::isfinite(c.y_m) ||
        !std::isfinite(c.orientation_rad)) {
      continue;
    }
    if (c.id == tracked_id_) return i;
    if (best < 0 || c.force_n > contacts.contacts[static_cast<std::size_t>(best)].force_n) best = i;
  }
  return best;
}

TactileServoStep TactileServoLaw::Update(const ContactSet& contacts, std::int64_t stamp_ns) {
  TactileServoStep step;
  const int index = Select(contacts);
  if (index < 0) {
    step.pid_reset = tracked_id_ >= 0;
    pid_.Reset();
    tracked_id_ = -1;
    step.twist[2] = p_.approach_speed_m_s;  // toward what the sensor touches
    step.twist = p_.projector_diagonal.cwiseProduct(step.twist);
    last_ = step;
    return step;
  }
  const ContactSet::Contact& c = contacts.contacts[static_cast<std::size_t>(index)];
  if (c.id != tracked_id_) {
    step.pid_reset = true;
    pid_.Reset();
    tracked_id_ = c.id;
    held_orientation_rad_ = c.orientation_rad;
  }
  step.in_contact = true;
  step.contact_id = c.id;
  step.measurement = Eigen::Vector4d(c.x_m, c.y_m, c.force_n, c.orientation_rad);
  step.error = step.measurement - p_.set_point;
  step.error[3] =
      c.eccentricity >= p_.min_eccentricity ? WrapHalfOpen(step.error[3], std::numbers::pi) : 0.0;
  // Without an axis, hold the last real orientation, so the derivative sees neither the
  // noise of a round blob nor a jump when an axis appears again.
  Eigen::Vector4d measurement = step.measurement;
  if (c.eccentricity < p_.min_eccentricity) {
    measurement[3] = held_orientation_rad_;
  } else {
    held_orientation_rad_ = c.orientation_rad;
  }
  step.command = pid_.Update(step.error, measurement, stamp_ns);
  if (pid_.stale_sample()) {
    TactileServoStep held = last_;
    held.stale = true;
    return held;
  }
  Vector6d twist = p_.projector_diagonal.cwiseProduct(jacobian_ * step.command);
  const bool linear_limited = LimitNorm(twist.head<3>(), p_.max_linear_m_s);
  const bool angular_limited = LimitNorm(twist.tail<3>(), p_.max_angular_rad_s);
  if (p_.pivot_at_contact) {
    const Eigen::Vector3d p_c(c.x_m, c.y_m, 0);
    twist.head<3>() -= Eigen::Vector3d(twist.tail<3>()).cross(p_c);
  }
  step.twist = twist;
  step.saturated = pid_.saturated().any() || linear_limited || angular_limited;
  last_ = step;
  return step;
}

}  // namespace vtp
