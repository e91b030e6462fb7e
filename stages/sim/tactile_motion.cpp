#include "stages/sim/tactile_motion.h"

#include <algorithm>
#include <cmath>

#include "pipeline/check.h"

namespace vtp {

TactileMotion::TactileMotion(const TactileSimParams& p, double start_x_m, double start_y_m)
    : p_(p), start_x_m_(start_x_m), start_y_m_(start_y_m) {
  VTP_CHECK(ParseMotion(p.motion, kind_));
}

double TactileMotion::RampedForceN(double t_s) const {
  if (t_s < 0) return 0;
  return p_.ramp_s > 0 ? p_.peak_force_n * std::min(1.0, t_s / p_.ramp_s) : p_.peak_force_n;
}

void TactileMotion::Travel(double t_s, MotionState& s) const {
  const double cos_d = std::cos(p_.direction_rad), sin_d = std::sin(p_.direction_rad);
  const double travel_s = t_s - p_.onset_s;
  const double covered = std::clamp(p_.speed_m_s * travel_s, 0.0, p_.distance_m);
  s.x_m += covered * cos_d;
  s.y_m += covered * sin_d;
  const bool moving = travel_s >= 0 && p_.speed_m_s > 0 && covered < p_.distance_m;
  if (moving) {
    s.velocity_x_m_s = p_.speed_m_s * cos_d;
    s.velocity_y_m_s = p_.speed_m_s * sin_d;
    s.slipping = true;
    s.shear_x_n = p_.friction_coefficient * s.force_n * cos_d;
    s.shear_y_n = p_.friction_coefficient * s.force_n * sin_d;
  }
}

MotionState TactileMotion::At(double t_s) const {
  MotionState s;
  s.x_m = start_x_m_;
  s.y_m = start_y_m_;
  s.orientation_rad = p_.orientation_rad;
  switch (kind_) {
    case MotionKind::kNone:
      break;
    case MotionKind::kPressHoldRelease: {
      const double phase = std::fmod(std::max(0.0, t_s), p_.press_period_s) / p_.press_period_s;
      double level = 0;
      if (phase < 0.25) {
        level = phase / 0.25;
      } else if (phase < 0.5) {
        level = 1;
      } else if (phase < 0.75) {
        level = (0.75 - phase) / 0.25;
      }
      s.force_n = level * p_.peak_force_n;
      const double omega = 2 * M_PI / p_.path_period_s;
      const double angle = omega * t_s, r = p_.path_radius_m;
      s.x_m += r * std::cos(angle);
      s.y_m += r * std::sin(angle);
      if (r > 0 && s.force_n > 0) {
        s.velocity_x_m_s = -r * omega * std::sin(angle);
        s.velocity_y_m_s = r * omega * std::cos(angle);
        s.slipping = true;
        const double speed = r * omega;
        s.shear_x_n = p_.friction_coefficient * s.force_n * s.velocity_x_m_s / speed;
        s.shear_y_n = p_.friction_coefficient * s.force_n * s.velocity_y_m_s / speed;
      }
      break;
    }
    case MotionKind::kSlide:
      s.force_n = RampedForceN(t_s);
      Travel(t_s, s);
      break;
    case MotionKind::kRoll:
      s.force_n = RampedForceN(t_s);
      Travel(t_s, s);
      s.slipping = false;  // rolling: the contact moves, the surfaces do not slide
      s.shear_x_n = s.shear_y_n = 0;
      break;
    case MotionKind::kRotate: {
      s.force_n = RampedForceN(t_s);
      const double turning_s = t_s - p_.onset_s;
      if (turning_s >= 0) {
        s.orientation_rad += p_.angular_speed_rad_s * turning_s;
        s.angular_velocity_rad_s = p_.angular_speed_rad_s;
        s.slipping = p_.angular_speed_rad_s != 0;
      }
      break;
    }
    case MotionKind::kStickSlip:
      s.force_n = RampedForceN(t_s);
      if (t_s < p_.onset_s) {
        const double built = p_.onset_s > 0 ? std::max(0.0, t_s) / p_.onset_s : 1.0;
        const double load = p_.friction_coefficient * s.force_n * built;
        s.shear_x_n = load * std::cos(p_.direction_rad);
        s.shear_y_n = load * std::sin(p_.direction_rad);
      } else {
        Travel(t_s, s);
      }
      break;
    case MotionKind::kLoadSteps: {
      int steps = 0;
      if (t_s >= p_.onset_s) {
        const double passed = std::floor((t_s - p_.onset_s) / p_.step_period_s) + 1;
        steps = static_cast<int>(std::min(passed, static_cast<double>(p_.step_count)));
      }
      s.force_n = p_.peak_force_n * steps / p_.step_count;
      break;
    }
  }
  return s;
}

}  // namespace vtp
