#include "stages/visual_servo/visual_servo.h"

#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/visual_servo/point_cloud_fit.h"
#include "stages/visual_servo/visual_params.h"

namespace vtp {

namespace {

bool Finite(const Pose3& p) {
  return p.rotation.coeffs().allFinite() && p.translation_m.allFinite() && p.rotation.norm() > 0.5;
}

}  // namespace

VisualServoMode VisualServoParams::ParsedMode() const {
  if (mode == "approach") return VisualServoMode::kApproach;
  if (mode == "maintain_adjust") return VisualServoMode::kMaintainAdjust;
  if (mode == "in_hand") return VisualServoMode::kInHand;
  if (mode == "explore") return VisualServoMode::kExplore;
  if (mode == "by_phase") return VisualServoMode::kByPhase;
  throw ConfigError(
      "mode",
      "mode = " + mode + ": must be approach, maintain_adjust, in_hand, explore or by_phase");
}

VisualServo::VisualServo(const Params& p) : p_((ValidateParams(p), p)), mode_(p.ParsedMode()) {
  approach_.p_target_O_m = visual::ParseVector3(p_.approach_point_o_m, "approach_point_o_m");
  approach_.direction_O =
      visual::ParseDirection(p_.approach_direction_o, "approach_direction_o", true);
  approach_.standoff_m = p_.standoff_m;
  contact_target_O_ = visual::ParseVector3(p_.contact_target_o_m, "contact_target_o_m");
  path_.profile = p_.explore;
  path_.start_O_m = contact_target_O_;
  path_.u_O = visual::ParseDirection(p_.explore_u_o, "explore_u_o");
  path_.w_O = visual::ParseDirection(p_.explore_w_o, "explore_w_o");
  twist_.body.assign(p_.body_frame);
  twist_.base.assign(p_.world_frame);
  twist_.expressed_in.assign(p_.world_frame);
}

void VisualServo::Start() {
  grasp_contact_O_.reset();
  if (!p_.grasp_contact_o_m.empty()) {
    grasp_contact_O_ = visual::ParseVector3(p_.grasp_contact_o_m, "grasp_contact_o_m");
  }
  X_WO_target_.reset();
  if (!p_.object_target_xyz_m.empty()) {
    X_WO_target_ = visual::ParsePose(p_.object_target_xyz_m, p_.object_target_quat_wxyz,
                                     "object_target_xyz_m", "object_target_quat_wxyz");
  }
  explore_start_ns_ = -1;
  slow_since_ns_ = -1;
  X_WO_in_hand_start_.reset();
  in_hand_start_ns_ = -1;
}

std::optional<VisualServoMode> VisualServo::ModeNow() {
  if (mode_ != VisualServoMode::kByPhase) return mode_;
  const Message<FusionState>* s = state.Latest();
  if (s == nullptr) return VisualServoMode::kApproach;
  switch (s->payload.phase) {
    case FusionPhase::kApproach:
      return VisualServoMode::kApproach;
    case FusionPhase::kMakeContact:
    case FusionPhase::kReorient:
    case FusionPhase::kTwoFingerContact:
    case FusionPhase::kGraspForce:
    case FusionPhase::kMaintain:
      return VisualServoMode::kMaintainAdjust;
    case FusionPhase::kManipulate:
      return VisualServoMode::kInHand;
    case FusionPhase::kExplore:
      return VisualServoMode::kExplore;
    default:
      return std::nullopt;
  }
}

Eigen::Isometry3d VisualServo::InHandTarget(const Eigen::Isometry3d& X_WO) {
  if (!X_WO_in_hand_start_) {
    X_WO_in_hand_start_ = X_WO;
    in_hand_start_ns_ = NowNs();
  }
  const auto& sched = p_.target_schedule;
  if (sched.empty()) return X_WO_target_ ? *X_WO_target_ : *X_WO_in_hand_start_;
  const double t_s = 1e-9 * static_cast<double>(NowNs() - in_hand_start_ns_);
  Eigen::Isometry3d target = *X_WO_in_hand_start_;
  for (std::size_t i = 0; i < sched.size() && sched[i] <= t_s; i += 7) {
    const Eigen::Vector3d d(sched[i + 1], sched[i + 2], sched[i + 3]);
    const Eigen::Vector3d r(sched[i + 4], sched[i + 5], sched[i + 6]);
    target = *X_WO_in_hand_start_;
    target.translation() += d;
    if (r.norm() > 0) {
      target.linear() =
          Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix() * target.linear();
    }
  }
  return target;
}

void VisualServo::Emit(const VisualServoCommand& c, std::int64_t origin_ns, bool valid) {
  last_ = c;
  twist_.linear_m_s = c.v_W_m_s;
  twist_.angular_rad_s = c.w_W_rad_s;
  twist.Emit(twist_, origin_ns);
  ServoStatus st;
  st.valid = valid;
  st.speed_m_s = c.v_W_m_s.norm();
  if (!valid || st.speed_m_s >= p_.converged_speed_m_s) {
    slow_since_ns_ = -1;
  } else if (slow_since_ns_ < 0) {
    slow_since_ns_ = origin_ns;
  }
  st.converged = slow_since_ns_ >= 0 &&
                 1e-9 * static_cast<double>(origin_ns - slow_since_ns_) >= p_.converged_hold_s;
  status.Emit(st, origin_ns);
}

void VisualServo::Tick(const Message<ContactSet>& m) {
  const Message<MarkerPose>* o = object.Latest();
  const Message<SensorPose>* s = sensor_pose.Latest();
  bool ok =
      o != nullptr && s != nullptr && o->payload.valid && o->payload.has_world && s->payload.valid;
  if (ok && (!Finite(o->payload.X_WO) || !Finite(s->payload.X_WS))) {
    CountBadInput();
    ok = false;
  }
  const std::optional<VisualServoMode> mode = ModeNow();
  ok = ok && mode.has_value();
  Eigen::Vector3d p_c_S = Eigen::Vector3d::Zero();
  if (ok && *mode != VisualServoMode::kApproach) {
    const visual::CentroidResult r = visual::ContactCentroid(m.payload, p_c_S);
    if (r == visual::CentroidResult::kNotFinite) CountBadInput();
    ok = r == visual::CentroidResult::kOk;
  }
  if (!ok) {
    ++invalid_ticks_;
    Emit(VisualServoCommand{}, m.origin_ns, false);
    return;
  }
  const Eigen::Isometry3d X_WO = o->payload.X_WO.ToIsometry();
  const Eigen::Isometry3d X_WS = s->payload.X_WS.ToIsometry();
  VisualServoCommand c;
  switch (*mode) {
    case VisualServoMode::kByPhase:  // resolved by ModeNow
    case VisualServoMode::kApproach:
      c = ApproachTwist(X_WO, X_WS, approach_, p_.gains);
      break;
    case VisualServoMode::kMaintainAdjust:
      c = MaintainAdjustTwist(X_WO, X_WS, p_c_S, contact_target_O_, p_.gains);
      break;
    case VisualServoMode::kInHand:
      if (!grasp_contact_O_) grasp_contact_O_ = RegisterContact(X_WO, X_WS, p_c_S);
      c = InHandTwist(X_WO, X_WS, p_c_S, *grasp_contact_O_, InHandTarget(X_WO), p_.gains);
      break;
    case VisualServoMode::kExplore:
      if (explore_start_ns_ < 0) explore_start_ns_ = NowNs();
      c = ExploreTwist(X_WO, X_WS, p_c_S, path_,
                       1e-9 * static_cast<double>(NowNs() - explore_start_ns_), p_.gains);
      break;
  }
  Emit(c, m.origin_ns, true);
}

void VisualServo::Process() {
  // In place: Tick reads no other message of this port.
  while (const Message<ContactSet>* m = contacts.ReadInPlace()) Tick(*m);
}

}  // namespace vtp
