#pragma once
/// @file
/// VisualServo: the visual half of the visuo-tactile framework paper's controller
/// (docs/fusion.md). From the object pose X_WO (MarkerPose, which must carry the world pose),
/// the sensor pose X_WS (SensorPose, from the kinematics) and the contacts on the sensor,
/// it commands the sensor twist V_WS_W of one of four modes (visual_servo_law.h):
///
/// - `approach`: move to approach_point_o_m (object frame) less standoff_m along the
///   approach direction, turning the sensor normal onto approach_direction_o by slerp;
/// - `maintain_adjust`: slide in the sensor's tangent plane until the contact centroid is
///   at contact_target_o_m on the object;
/// - `in_hand`: the contact is fixed in the object frame (latched at the first tick with a
///   contact, or grasp_contact_o_m); move the held object to object_target_* (empty: the
///   pose at that first tick, i.e. hold it still);
/// - `explore`: slide along an S-shaped path in the object frame starting at
///   contact_target_o_m, along explore_u_o with sideways excursions along explore_w_o.
///
/// Trigger: each `contacts` message (the tactile rate) emits one twist; `object` and
/// `sensor_pose` are sampled (latest). A tick with no world object pose, no sensor pose,
/// or (modes that need one) no contact emits a zero twist, so a plant that samples the
/// newest twist stops; it counts in invalid_ticks(). Non-finite inputs count as bad input.
/// Exploration time runs from the first valid tick, on the graph clock.
///
/// Ports (out `status`: ServoStatus per twist, converged below converged_speed_m_s):
/// in `contacts` (ContactSet, queue), `object` (MarkerPose, latest), `sensor_pose`
/// (SensorPose, latest); out `twist` (Twist V_WS_W: body = body_frame, base and
/// expressed_in = world_frame).
///
///   servo:
///     kind: VisualServo
///     params: {mode: maintain_adjust, contact_target_o_m: "0 0.01 0.02",
///              position_gain_per_s: 2, max_speed_m_s: 0.02}

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/stage.h"
#include "stages/fusion/fusion_types.h"
#include "stages/fusion/sensor_pose.h"
#include "stages/tactile/tactile_frame.h"
#include "stages/vision/servo_types.h"
#include "stages/vision/vision_types.h"
#include "stages/visual_servo/visual_params.h"
#include "stages/visual_servo/visual_servo_law.h"

namespace vtp {

/// kByPhase: the law follows the newest FusionState's phase (approach → approach; make
/// contact … maintain → maintain_adjust; manipulate → in_hand; explore → explore; any
/// other phase → a zero twist).
enum class VisualServoMode { kApproach, kMaintainAdjust, kInHand, kExplore, kByPhase };

struct VisualServoParams {
  std::string mode = "approach";
  VisualServoGains gains;
  std::string approach_point_o_m = "0 0 0";
  std::string approach_direction_o = "0 0 -1";
  double standoff_m = 0;
  std::string contact_target_o_m = "0 0 0";
  std::string grasp_contact_o_m;
  std::string object_target_xyz_m;
  std::string object_target_quat_wxyz;
  ExplorationProfile explore;
  std::string explore_u_o = "1 0 0";
  double converged_speed_m_s = 0.0005;
  double converged_hold_s = 0.1;
  std::vector<double> target_schedule;
  std::string explore_w_o = "0 1 0";
  std::string body_frame = "sensor";
  std::string world_frame = "world";

  template <class V>
  void Visit(V& v) {
    v("mode", mode, "approach | maintain_adjust | in_hand | explore | by_phase (the state's)")
        .OneOf({"approach", "maintain_adjust", "in_hand", "explore", "by_phase"});
    gains.Visit(v);
    v("approach_point_o_m", approach_point_o_m, "approach: target point in the object frame")
        .Satisfies(visual::kVector3Rule, [](const std::string& t) { return visual::IsVector3(t); });
    v("approach_direction_o", approach_direction_o,
      "approach: desired sensor normal in the object frame; \"0 0 0\": line of sight")
        .Satisfies("a direction \"x y z\" or \"0 0 0\"",
                   [](const std::string& t) { return visual::IsDirection(t, true); });
    v("standoff_m", standoff_m, "approach: stop this far short of the point").NonNegative();
    v("contact_target_o_m", contact_target_o_m,
      "maintain_adjust: desired contact point in the object frame; explore: the start")
        .Satisfies(visual::kVector3Rule, [](const std::string& t) { return visual::IsVector3(t); });
    v("grasp_contact_o_m", grasp_contact_o_m,
      "in_hand: the contact in the object frame; empty: latched at the first contact")
        .Satisfies(std::string("empty or ") + visual::kVector3Rule,
                   [](const std::string& t) { return t.empty() || visual::IsVector3(t); });
    v("object_target_xyz_m", object_target_xyz_m,
      "in_hand: X_WO target translation; empty: hold the pose of the first tick")
        .Satisfies(
            "set together with object_target_quat_wxyz (or leave both empty)",
            [this](const std::string& t) { return t.empty() == object_target_quat_wxyz.empty(); })
        .Satisfies(std::string("empty or ") + visual::kVector3Rule,
                   [](const std::string& t) { return t.empty() || visual::IsVector3(t); });
    v("object_target_quat_wxyz", object_target_quat_wxyz,
      "in_hand: X_WO target rotation \"w x y z\" (with object_target_xyz_m)")
        .Satisfies(
            "a unit quaternion \"w x y z\" (norm within 1e-3 of 1) when set with "
            "object_target_xyz_m",
            [this](const std::string& q) {
              return q.empty() || object_target_xyz_m.empty() || visual::IsUnitQuaternion(q);
            });
    explore.Visit(v, "explore_speed_m_s");
    v("explore_u_o", explore_u_o, "explore: along-track direction in the object frame")
        .Satisfies("a non-zero direction \"x y z\"",
                   [](const std::string& t) { return visual::IsDirection(t); });
    v("explore_w_o", explore_w_o, "explore: sideways direction, orthogonal to explore_u_o")
        .Satisfies("a non-zero direction \"x y z\"",
                   [](const std::string& t) { return visual::IsDirection(t); })
        .Satisfies("orthogonal to explore_u_o", [this](const std::string& t) {
          if (!visual::IsDirection(t) || !visual::IsDirection(explore_u_o)) return true;
          const Eigen::Vector3d u = visual::ParseDirection(explore_u_o, "explore_u_o");
          return std::abs(u.dot(visual::ParseDirection(t, "explore_w_o"))) < 1e-6;
        });
    v("body_frame", body_frame, "Twist.body: the sensor frame S")
        .Satisfies(visual::kFrameNameRule, visual::IsFrameName);
    v("world_frame", world_frame, "Twist.base and expressed_in: W")
        .Satisfies(visual::kFrameNameRule, visual::IsFrameName);
    v("converged_speed_m_s", converged_speed_m_s,
      "status: converged while |v| stays below this (the grasping paper's 0.5 mm/s)")
        .Positive();
    v("converged_hold_s", converged_hold_s, "status: ... for at least this long").NonNegative();
    v("target_schedule", target_schedule,
      "in_hand: flat list of [t_s, dx, dy, dz, rx, ry, rz]: object targets relative to its "
      "pose when in_hand starts (m, rotation vector in rad, in W), each from t_s after it")
        .Satisfies("whole 7-tuples [t_s, dx, dy, dz, rx, ry, rz]",
                   [](const std::vector<double>& s) { return s.size() % 7 == 0; })
        .Satisfies("finite, with increasing times t_s", [](const std::vector<double>& s) {
          for (std::size_t i = 0; i < s.size(); ++i) {
            if (!std::isfinite(s[i]) || (i % 7 == 0 && i > 0 && !(s[i] > s[i - 7]))) return false;
          }
          return true;
        });
  }
  VisualServoMode ParsedMode() const;
};

class VisualServo final : public StageOf<VisualServo> {
 public:
  using Params = VisualServoParams;
  static constexpr std::string_view kKind = "VisualServo";
  static constexpr std::string_view kDoc =
      "visual servo of the visuo-tactile framework: approach (slerp of the normal), "
      "maintain/adjust sliding, in-hand manipulation, S-shaped exploration; sensor twist "
      "V_WS_W";

  explicit VisualServo(const Params& p);
  void Start() override;
  void Process() override;

  /// Ticks that emitted a zero twist (no world object pose, sensor pose or contact).
  std::uint64_t invalid_ticks() const { return invalid_ticks_; }
  const VisualServoCommand& last_command() const { return last_; }
  /// in_hand: the contact held in the object frame, once latched.
  const std::optional<Eigen::Vector3d>& grasp_contact_O() const { return grasp_contact_O_; }
  std::vector<NamedCount> ExtraCounters() const override {
    return {{"invalid_ticks", invalid_ticks_}};
  }

  InputPort<ContactSet> contacts{*this, "contacts"};
  InputPort<MarkerPose> object{*this, "object", InputMode::kLatest};
  InputPort<SensorPose> sensor_pose{*this, "sensor_pose", InputMode::kLatest};
  InputPort<FusionState> state{*this, "state", InputMode::kLatest, true};  ///< by_phase
  OutputPort<Twist> twist{*this, "twist"};
  /// One per twist: valid (the law ran), speed_m_s = |v|, converged (below
  /// converged_speed_m_s for converged_hold_s); the pixel fields are ImageServo's, 0 here.
  OutputPort<ServoStatus> status{*this, "status"};

 private:
  void Tick(const Message<ContactSet>& m);
  void Emit(const VisualServoCommand& c, std::int64_t origin_ns, bool valid);
  /// The law this tick runs: mode_, or the state's phase's (nullopt: none, a zero twist).
  std::optional<VisualServoMode> ModeNow();
  /// in_hand's X_WO target now (the schedule's, the parameter's, or the start pose).
  Eigen::Isometry3d InHandTarget(const Eigen::Isometry3d& X_WO);

  Params p_;
  VisualServoMode mode_;
  ApproachTarget approach_;
  Eigen::Vector3d contact_target_O_;
  ExplorationPath path_;
  std::optional<Eigen::Vector3d> grasp_contact_O_;
  std::optional<Eigen::Isometry3d> X_WO_target_;
  std::int64_t explore_start_ns_ = -1;
  std::optional<Eigen::Isometry3d> X_WO_in_hand_start_;
  std::int64_t in_hand_start_ns_ = -1;
  VisualServoCommand last_;
  Twist twist_;
  std::uint64_t invalid_ticks_ = 0;
  std::int64_t slow_since_ns_ = -1;  ///< origin time since |v| is below the threshold
};

}  // namespace vtp
