#pragma once
/// @file
/// TwistFusion: blends the tactile and visual twists of the sensor and sends the result
/// to the world frame (visuo-tactile framework paper), optionally with one modality given
/// priority (grasping paper's prioritized composition, in projector form; twist_fusion.h).
///
/// Each `tactile` message (the fast trigger) gives one output. The newest `visual` twist
/// is sampled; older than visual_timeout_s (graph time between the two messages' stamps),
/// or absent, it counts as zero. Both are taken in the sensor frame S: a visual twist
/// expressed in world_frame is rotated into S first; one expressed in another frame, or a
/// tactile twist not expressed in sensor_frame, is counted as bad input (a tactile one is
/// then skipped, a visual one ignored). Then, with the 0/1 projectors,
///   none:     V_s = P_tact·V_tact + P_vis·V_vis
///   tactile:  V_s = P_tact·V_tact + (I − P_tact)·P_vis·V_vis
///   visual:   V_s = P_vis·V_vis + (I − P_vis)·P_tact·V_tact
/// and V_s goes to the world with X_WS (the newest `pose`, else the parameters):
///   world_twist: sensor_origin  →  V_WS_W = blkdiag(R, R)·V_s (velocity of S's origin)
///   world_twist: spatial        →  Ad_X_WS·V_s (the paper's adjoint; linear part is the
///                                  velocity of the body point at W's origin)
/// The projectors (and, with priority_from_state, the priority unless it is none) come
/// from the newest `state` when one is connected and has arrived, else from the parameters.
///
/// Ports: in `tactile` (Twist, queue, optional), `visual` (Twist, latest, optional) — with
/// `trigger: visual` the roles swap: each visual twist gives one output and the newest
/// tactile twist (zero before the first) is sampled — `state`
/// (FusionState, latest, optional), `pose` (SensorPose X_WS, latest, optional); out `twist`
/// (Twist: body sensor_frame, base and expressed_in world_frame) and `state` (FusionState:
/// the projectors and priority applied, phase and error norms passed on from the input).
///
///   fusion:
///     kind: TwistFusion
///     params: {p_tact_diagonal: [0, 0, 1, 1, 1, 0], p_vis_diagonal: [1, 1, 0, 0, 0, 0],
///              priority: tactile, sensor_xyz_m: [0.4, 0, 0.2]}

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/stage.h"
#include "stages/fusion/fusion_params.h"
#include "stages/fusion/fusion_payloads.h"
#include "stages/fusion/fusion_types.h"
#include "stages/fusion/sensor_pose.h"
#include "stages/fusion/twist_fusion.h"

namespace vtp {

struct TwistFusionParams {
  std::vector<double> p_tact_diagonal = {0, 0, 1, 1, 1, 0};
  std::vector<double> p_vis_diagonal = {1, 1, 0, 0, 0, 0};
  std::string priority = "tactile";
  bool priority_from_state = true;
  std::vector<double> sensor_xyz_m = {0, 0, 0};
  std::vector<double> sensor_quat_wxyz = {1, 0, 0, 0};
  std::string world_twist = "sensor_origin";
  double visual_timeout_s = 0.1;
  std::string trigger = "tactile";
  std::string sensor_frame = "sensor";
  std::string world_frame = "world";

  template <class V>
  void Visit(V& v) {
    v("p_tact_diagonal", p_tact_diagonal,
      "default P_tact diagonal (vx vy vz wx wy wz), 0 or 1; the paper's maintain phase")
        .Satisfies(kProjectorRule, ProjectorList);
    v("p_vis_diagonal", p_vis_diagonal, "default P_vis diagonal, 0 or 1")
        .Satisfies(kProjectorRule, ProjectorList);
    v("priority", priority, "tactile, visual or none: which projected twist wins on overlap")
        .OneOf({"tactile", "visual", "none"});
    v("priority_from_state", priority_from_state,
      "with a state input, take the priority from its tactile_priority");
    v("sensor_xyz_m", sensor_xyz_m, "X_WS translation [x, y, z] when no pose input has arrived")
        .Satisfies(FiniteListRule(3), IsFiniteList(3));
    v("sensor_quat_wxyz", sensor_quat_wxyz, "X_WS rotation, unit quaternion [w, x, y, z]")
        .Satisfies(kUnitQuaternionRule, UnitQuaternionList);
    v("world_twist", world_twist,
      "sensor_origin: V_WS_W at S's origin (blkdiag(R, R)); spatial: the adjoint Ad_X_WS")
        .OneOf({"sensor_origin", "spatial"});
    v("visual_timeout_s", visual_timeout_s, "an older visual twist counts as zero; 0: never")
        .NonNegative();
    v("trigger", trigger,
      "tactile: each tactile twist gives one output (visual sampled); visual: each visual "
      "twist does (a vision-only loop; the newest tactile twist, if any, is sampled)")
        .OneOf({"tactile", "visual"});
    v("sensor_frame", sensor_frame, "the sensor frame S the input twists are expressed in")
        .Satisfies(kFrameNameRule, FrameName)
        .Satisfies("different from world_frame",
                   [this](const std::string& f) { return f != world_frame; });
    v("world_frame", world_frame, "the world frame W of the output twist")
        .Satisfies(kFrameNameRule, FrameName);
  }
};

/// "tactile" | "visual" | "none". @throws ConfigError naming `field`.
FusionPriority ParseFusionPriority(const std::string& text, const std::string& field);

class TwistFusion final : public StageOf<TwistFusion> {
 public:
  using Params = TwistFusionParams;
  static constexpr std::string_view kKind = "TwistFusion";
  static constexpr std::string_view kDoc =
      "V_s = P_tact V_tact + P_vis V_vis (optionally one modality prioritized), sent to the "
      "world frame by X_WS";

  explicit TwistFusion(const Params& p);
  void Process() override;

  /// Visual twists used / treated as zero because they were older than the timeout.
  std::uint64_t stale_visual() const { return stale_visual_; }
  /// The last twist emitted (for tests and tools; not synchronized with Process).
  const Twist& last_twist() const { return out_; }

  InputPort<Twist> tactile;  ///< queue (trigger: tactile) or latest; optional
  InputPort<Twist> visual;   ///< latest (trigger: tactile) or queue; optional
  InputPort<FusionState> state_in{*this, "state", InputMode::kLatest, /*optional=*/true};
  InputPort<SensorPose> pose{*this, "pose", InputMode::kLatest, /*optional=*/true};
  OutputPort<Twist> twist{*this, "twist"};
  OutputPort<FusionState> state{*this, "state"};

 private:
  /// The visual twist in S, or zero (absent, stale, bad frame).
  Vector6d VisualInSensor(const Message<Twist>* m, const Eigen::Isometry3d& X_WS,
                          std::int64_t now_stamp_ns);
  Eigen::Isometry3d CurrentSensorPose();
  /// One output; `visual_message` null: none (or too old).
  void Fuse(const Message<Twist>& tactile_message, const Message<Twist>* visual_message);

  Params p_;
  FusionPriority priority_;
  bool spatial_;
  Vector6d p_tact_;
  Vector6d p_vis_;
  Eigen::Isometry3d X_WS_default_;
  Message<Twist> in_;
  Message<Twist> visual_in_;
  Twist out_;
  std::uint64_t last_bad_visual_seq_ = ~0ull;
  std::uint64_t last_bad_state_seq_ = ~0ull;
  std::uint64_t last_bad_pose_seq_ = ~0ull;
  std::uint64_t stale_visual_ = 0;
};

}  // namespace vtp
