#include "schemas/grasp_convert.h"

#include <algorithm>

#include "schemas/convert_checks.h"

namespace vtp {

using convert::CheckFinite;
using convert::CheckName;
using convert::Reject;

namespace {

bool CheckPair(const google::protobuf::RepeatedField<double>& d, const char* where,
               std::string* why) {
  if (d.size() != 2) return Reject(why, where, std::to_string(d.size()) + " entries, must have 2");
  if (!convert::AllFinite(d)) return Reject(why, where, "non-finite entry");
  return true;
}

bool CheckPhase(int phase, const char* where, std::string* why) {
  if (v1::FusionPhase_IsValid(phase)) return true;
  return Reject(why, where, "unknown value " + std::to_string(phase));
}

}  // namespace

void ToProto(const GripperCommand& in, v1::GripperCommand* out) {
  out->set_phase(static_cast<v1::FusionPhase>(in.phase));
  out->set_approach_speed_m_s(in.approach_speed_m_s);
  out->set_v_tool_m_s(in.v_tool_m_s);
  out->set_v_gripper_m_s(in.v_gripper_m_s);
  out->mutable_finger_closing_m_s()->Assign(in.finger_closing_m_s.begin(),
                                            in.finger_closing_m_s.end());
  out->set_roll_rad_s(in.roll_rad_s);
  out->set_repush_finger(in.repush_finger);
  v1::Vector3* r = out->mutable_repush_m_s();
  r->set_x(in.repush_m_s.x());
  r->set_y(in.repush_m_s.y());
  r->set_z(in.repush_m_s.z());
  out->set_stop(in.stop);
  out->set_flags(in.flags);
  out->mutable_finger_force_n()->Assign(in.finger_force_n.begin(), in.finger_force_n.end());
  out->set_desired_force_n(in.desired_force_n);
}

bool FromProto(const v1::GripperCommand& in, GripperCommand* out, std::string* why) {
  const Eigen::Vector3d repush(in.repush_m_s().x(), in.repush_m_s().y(), in.repush_m_s().z());
  if (!CheckPhase(in.phase(), "GripperCommand.phase", why) ||
      !CheckFinite(in.approach_speed_m_s(), "GripperCommand.approach_speed_m_s", why) ||
      !CheckFinite(in.v_tool_m_s(), "GripperCommand.v_tool_m_s", why) ||
      !CheckFinite(in.v_gripper_m_s(), "GripperCommand.v_gripper_m_s", why) ||
      !CheckPair(in.finger_closing_m_s(), "GripperCommand.finger_closing_m_s", why) ||
      !CheckFinite(in.roll_rad_s(), "GripperCommand.roll_rad_s", why) ||
      !CheckPair(in.finger_force_n(), "GripperCommand.finger_force_n", why) ||
      !CheckFinite(in.desired_force_n(), "GripperCommand.desired_force_n", why)) {
    return false;
  }
  if (in.repush_finger() < -1 || in.repush_finger() > 1) {
    return Reject(why, "GripperCommand.repush_finger",
                  std::to_string(in.repush_finger()) + ", must be -1, 0 or 1");
  }
  if (!repush.allFinite()) return Reject(why, "GripperCommand.repush_m_s", "not finite");
  out->phase = static_cast<FusionPhase>(in.phase());
  out->approach_speed_m_s = in.approach_speed_m_s();
  out->v_tool_m_s = in.v_tool_m_s();
  out->v_gripper_m_s = in.v_gripper_m_s();
  std::copy(in.finger_closing_m_s().begin(), in.finger_closing_m_s().end(),
            out->finger_closing_m_s.begin());
  out->roll_rad_s = in.roll_rad_s();
  out->repush_finger = in.repush_finger();
  out->repush_m_s = repush;
  out->stop = in.stop();
  out->flags = in.flags();
  std::copy(in.finger_force_n().begin(), in.finger_force_n().end(), out->finger_force_n.begin());
  out->desired_force_n = in.desired_force_n();
  return true;
}

void ToProto(const PhaseEvent& in, v1::PhaseEvent* out) {
  out->set_from(static_cast<v1::FusionPhase>(in.from));
  out->set_to(static_cast<v1::FusionPhase>(in.to));
  out->set_reason(in.reason.c_str(), in.reason.size());
  out->set_time_ns(in.time_ns);
}

bool FromProto(const v1::PhaseEvent& in, PhaseEvent* out, std::string* why) {
  if (!CheckPhase(in.from(), "PhaseEvent.from", why) ||
      !CheckPhase(in.to(), "PhaseEvent.to", why) ||
      !CheckName(in.reason(), FixedString<64>::kCapacity, "PhaseEvent.reason", why)) {
    return false;
  }
  out->from = static_cast<FusionPhase>(in.from());
  out->to = static_cast<FusionPhase>(in.to());
  out->reason.assign(in.reason());
  out->time_ns = in.time_ns();
  return true;
}

}  // namespace vtp
