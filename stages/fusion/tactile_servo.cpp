#include "stages/fusion/tactile_servo.h"

#include <algorithm>
#include <cmath>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/fusion/fusion_params.h"

namespace vtp {

namespace {

bool ContactsFinite(const ContactSet& set) {
  const int n = std::clamp(set.count, 0, ContactSet::kMaxContacts);
  for (int i = 0; i < n; ++i) {
    const ContactSet::Contact& c = set.contacts[static_cast<std::size_t>(i)];
    if (!std::isfinite(c.x_m) || !std::isfinite(c.y_m) || !std::isfinite(c.force_n) ||
        !std::isfinite(c.orientation_rad) || !std::isfinite(c.eccentricity)) {
      return false;
    }
  }
  return set.count >= 0 && set.count <= ContactSet::kMaxContacts;
}

}  // namespace

TactileServoLawParams TactileServoParams::ToLaw() const {
  TactileServoLawParams law;
  law.set_point = Eigen::Vector4d(set_x_m, set_y_m, set_force_n, set_orientation_rad);
  law.pid.kp = ToVector<4>(kp);
  law.pid.ki = ToVector<4>(ki);
  law.pid.kd = ToVector<4>(kd);
  law.pid.integral_limit = ToVector<4>(integral_limit);
  law.pid.output_limit = ToVector<4>(output_limit);
  law.pid.derivative_filter_s = derivative_filter_s;
  law.pid.max_dt_s = max_dt_s;
  law.jacobian_scale = ToVector<6>(jacobian_scale);
  law.projector_diagonal = ToVector<6>(projector_diagonal);
  law.min_force_n = min_force_n;
  law.min_eccentricity = min_eccentricity;
  law.max_linear_m_s = max_linear_m_s;
  law.max_angular_rad_s = max_angular_rad_s;
  law.approach_speed_m_s = approach_speed_m_s;
  law.pivot_at_contact = pivot_at_contact;
  return law;
}

TactileServo::TactileServo(const Params& p) : p_((ValidateParams(p), p)), law_(p_.ToLaw()) {
  twist_.body.assign(p_.sensor_frame);
  twist_.base.assign(p_.base_frame);
  twist_.expressed_in.assign(p_.sensor_frame);
}

void TactileServo::Process() {
  while (const Message<ContactSet>* in = contacts.ReadInPlace()) {
    if (!ContactsFinite(in->payload)) {
      CountBadInput();
      continue;
    }
    const TactileServoStep step = law_.Update(in->payload, in->origin_ns);
    if (step.stale) {
      CountBadInput();
      continue;
    }
    twist_.linear_m_s = step.twist.head<3>();
    twist_.angular_rad_s = step.twist.tail<3>();
    twist.Emit(twist_, in->origin_ns);

    TactileServoStatus s;
    s.in_contact = step.in_contact;
    s.pid_reset = step.pid_reset;
    s.saturated = step.saturated;
    s.contact_id = step.contact_id;
    s.error = step.error;
    s.command = step.command;
    s.error_norm = step.error.norm();
    status.Emit(s, in->origin_ns);
  }
}

}  // namespace vtp
