#include "stages/plant/servo_float.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "pipeline/params.h"

namespace vtp {

ServoFloatGrasp::ServoFloatGrasp(const Params& p) : p_(p) { ValidateParams(p_); }

void ServoFloatGrasp::Step(const PlantTruth& t, std::int64_t origin_ns) {
  if (!grasping_) {
    const Message<ServoStatus>* s = servo.Latest();
    grasping_ = !servo.connected() || (s != nullptr && s->payload.valid && s->payload.converged);
  }
  // The grasp axis a (finger 1 = left → finger 2 = right) is −y_T.
  const Eigen::Vector3d a_W = -(t.X_WT.rotation * Eigen::Vector3d::UnitY());
  const double net_n = (t.contacts[0].force_W + t.contacts[1].force_W).dot(a_W);
  const double dt = last_time_s_ < 0 ? 0 : t.time_s - last_time_s_;
  last_time_s_ = t.time_s;
  const double alpha = p_.wrist_filter_s > 0 ? dt / (p_.wrist_filter_s + dt) : 1.0;
  wrist_n_ += alpha * (net_n - wrist_n_);

  GripperCommand c;
  FusionState st;
  st.p_vis_diagonal = {1, 1, 1, 1, 1, 1};
  if (grasping_) {
    const double limit = p_.max_speed_m_s;
    // The wrist feels −net: the arm gives way, moving the tool against the push.
    c.v_tool_m_s = std::clamp(-p_.compliance_gain_m_s_per_n * wrist_n_, -limit, limit);
    const bool both = t.contacts[0].in_contact && t.contacts[1].in_contact;
    const double f_avg = 0.5 * (t.contacts[0].normal_force_n + t.contacts[1].normal_force_n);
    const double closing =
        both ? p_.force_gain_m_s_per_n * (p_.desired_force_n - f_avg) : p_.closing_speed_m_s;
    c.v_gripper_m_s = -std::clamp(closing, -limit, limit);
    c.finger_force_n = {t.contacts[0].normal_force_n, t.contacts[1].normal_force_n};
    c.desired_force_n = p_.desired_force_n;
    st.p_vis_diagonal = {1, 1, 0, 0, 0, 0};
  }
  grasp.Emit(c, origin_ns);
  state.Emit(st, origin_ns);
}

void ServoFloatGrasp::Process() {
  while (truth.Read(in_)) Step(in_.payload, in_.origin_ns);
}

}  // namespace vtp
