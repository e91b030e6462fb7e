#include "stages/fusion/twist_fusion_stage.h"

#include <cmath>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/fusion/fusion_params.h"

namespace vtp {

namespace {

bool IsProjector(const std::array<double, 6>& d) {
  for (double x : d) {
    if (x != 0 && x != 1) return false;
  }
  return true;
}

Vector6d ToTwistVector(const Twist& t) {
  Vector6d v;
  v << t.linear_m_s, t.angular_rad_s;
  return v;
}

}  // namespace

FusionPriority ParseFusionPriority(const std::string& text, const std::string& field) {
  if (text == "tactile") return FusionPriority::kTactile;
  if (text == "visual") return FusionPriority::kVisual;
  Require(text == "none", field, text, "must be tactile, visual or none");
  return FusionPriority::kNone;
}

TwistFusion::TwistFusion(const Params& p)
    : tactile(*this, "tactile", p.trigger == "visual" ? InputMode::kLatest : InputMode::kQueue,
              /*optional=*/true),
      visual(*this, "visual", p.trigger == "visual" ? InputMode::kQueue : InputMode::kLatest,
             /*optional=*/true),
      p_((ValidateParams(p), p)),
      priority_(ParseFusionPriority(p_.priority, "priority")),
      spatial_(p_.world_twist == "spatial"),
      p_tact_(ToVector<6>(p_.p_tact_diagonal)),
      p_vis_(ToVector<6>(p_.p_vis_diagonal)),
      X_WS_default_(
          PoseFromLists(p_.sensor_xyz_m, p_.sensor_quat_wxyz, "sensor_xyz_m", "sensor_quat_wxyz")) {
  out_.body.assign(p_.sensor_frame);
  out_.base.assign(p_.world_frame);
  out_.expressed_in.assign(p_.world_frame);
}

Eigen::Isometry3d TwistFusion::CurrentSensorPose() {
  const Message<SensorPose>* m = pose.Latest();
  if (m == nullptr || !m->payload.valid) return X_WS_default_;
  const Pose3& x = m->payload.X_WS;
  const bool ok = x.translation_m.allFinite() && x.rotation.coeffs().allFinite() &&
                  std::abs(x.rotation.norm() - 1.0) < 1e-3;
  if (!ok) {
    if (m->seq != last_bad_pose_seq_) {
      CountBadInput();
      last_bad_pose_seq_ = m->seq;
    }
    return X_WS_default_;
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = x.rotation.normalized().toRotationMatrix();
  X.translation() = x.translation_m;
  return X;
}

Vector6d TwistFusion::VisualInSensor(const Message<Twist>* m, const Eigen::Isometry3d& X_WS,
                                     std::int64_t now_stamp_ns) {
  if (m == nullptr) return Vector6d::Zero();
  const auto timeout_ns = static_cast<std::int64_t>(p_.visual_timeout_s * 1e9);
  if (timeout_ns > 0 && now_stamp_ns - m->stamp_ns > timeout_ns) {
    ++stale_visual_;
    return Vector6d::Zero();
  }
  const Twist& t = m->payload;
  const Vector6d v = ToTwistVector(t);
  const std::string_view frame = t.expressed_in.view();
  const bool in_sensor = frame.empty() || frame == p_.sensor_frame;
  const bool in_world = frame == p_.world_frame;
  if (!v.allFinite() || !(in_sensor || in_world)) {
    if (m->seq != last_bad_visual_seq_) {
      CountBadInput();
      last_bad_visual_seq_ = m->seq;
    }
    return Vector6d::Zero();
  }
  if (in_sensor) return v;
  return RotateTwist(X_WS.linear().transpose()) * v;  // V_·_W → V_·_S
}

void TwistFusion::Fuse(const Message<Twist>& m, const Message<Twist>* visual_message) {
  const Twist& t = m.payload;
  const std::string_view frame = t.expressed_in.view();
  const Vector6d v_tact = ToTwistVector(t);
  if (!v_tact.allFinite() || !(frame.empty() || frame == p_.sensor_frame)) {
    CountBadInput();
    return;
  }

  Vector6d p_tact = p_tact_;
  Vector6d p_vis = p_vis_;
  FusionPriority priority = priority_;
  FusionState st;
  if (const Message<FusionState>* s = state_in.Latest()) {
    if (IsProjector(s->payload.p_tact_diagonal) && IsProjector(s->payload.p_vis_diagonal)) {
      st = s->payload;
      p_tact = Eigen::Map<const Vector6d>(st.p_tact_diagonal.data());
      p_vis = Eigen::Map<const Vector6d>(st.p_vis_diagonal.data());
      if (p_.priority_from_state && priority != FusionPriority::kNone) {
        priority = st.tactile_priority ? FusionPriority::kTactile : FusionPriority::kVisual;
      }
    } else if (s->seq != last_bad_state_seq_) {
      CountBadInput();
      last_bad_state_seq_ = s->seq;
    }
  }

  const Eigen::Isometry3d X_WS = CurrentSensorPose();
  const Vector6d v_vis = VisualInSensor(visual_message, X_WS, m.stamp_ns);
  const Vector6d v_s = FuseTwists(p_tact, v_tact, p_vis, v_vis, priority);
  const Vector6d v_w =
      spatial_ ? Vector6d(Adjoint(X_WS) * v_s) : Vector6d(RotateTwist(X_WS.linear()) * v_s);
  out_.linear_m_s = v_w.head<3>();
  out_.angular_rad_s = v_w.tail<3>();
  twist.Emit(out_, m.origin_ns);

  for (int i = 0; i < 6; ++i) {
    st.p_tact_diagonal[static_cast<std::size_t>(i)] = p_tact[i];
    st.p_vis_diagonal[static_cast<std::size_t>(i)] = p_vis[i];
  }
  st.tactile_priority = priority != FusionPriority::kVisual;
  state.Emit(st, m.origin_ns);
}

void TwistFusion::Process() {
  if (p_.trigger != "visual") {
    while (tactile.Read(in_)) Fuse(in_, visual.Latest());
    return;
  }
  // Each visual twist triggers; the tactile twist is the newest one, or zero.
  while (visual.Read(visual_in_)) {
    if (const Message<Twist>* t = tactile.Latest()) {
      in_ = *t;
    } else {
      in_ = Message<Twist>{};
      in_.payload.expressed_in.assign(p_.sensor_frame);
    }
    in_.stamp_ns = visual_in_.stamp_ns;
    in_.origin_ns = visual_in_.origin_ns;
    Fuse(in_, &visual_in_);
  }
}

}  // namespace vtp
