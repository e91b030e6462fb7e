#pragma once
/// @file
/// PlantSim: the closed-loop plant — a velocity-controlled arm with a two-finger
/// parallel gripper grasping a cylinder (or tube) on a force/torque-sensing mount, with
/// a simulated tactile array on each fingertip. A source stepped at the control rate
/// (250 Hz by default) under `clock: simulated`; the twist it obeys comes back from the
/// controller through a `latest` edge, the one legal kind of cycle (docs/runtime.md).
///
/// Each step reads the newest tool twist V_WT_W (linear velocity of the tool frame T's
/// origin and its angular velocity, both in W; none yet = at rest) and the newest
/// gripper opening rate, advances PlantModel (stages/plant/plant_model.h: frames, contact
/// geometry, friction, the object's state and the F/T reading), then renders each
/// finger's raw TactileFrame with a TactileSimModel from the plant's contact line
/// (TactileSimModel::RenderContacts: same Hertz laws, calibration spread, noise and
/// faults as TactileSim). The first call publishes the initial state; every later call
/// one step. A twist or command with a non-finite value is counted as bad input and
/// treated as zero.
///
/// Ports: in `twist` (Twist, latest, optional: the twist of its `body` frame, "tool" (or
/// empty), "sensor_left" or "sensor_right", both parts in W; another body is bad input),
/// in `gripper` (PlantCommand, latest, optional), in `grasp` (GripperCommand, latest,
/// optional: the grasp supervisor's command, plant_command.h; all three add up); out
/// `tactile_left`, `tactile_right` (TactileFrame, raw counts; every tactile_every-th step),
/// `contact_truth_left`, `contact_truth_right` (ContactTruth of the tactile model, with the
/// frames), `truth` (PlantTruth), `sensor_pose_left`, `sensor_pose_right` (SensorPose X_WS),
/// `object_pose` (MarkerPose with the exact X_WO, every object_pose_every-th step: a perfect marker
/// tracker, camera C = W, for loops that run without the camera).
///
///   plant:
///     kind: PlantSim
///     params: {control_rate_hz: 250, object: cylinder, object_radius_m: 0.02,
///              opening_m: 0.06, contact_stiffness_n_m: 1000, friction_coefficient: 0.5}
///   connections:
///     - {from: fusion.twist, to: plant.twist}       # latest: the feedback cycle
///     - {from: supervisor.gripper, to: plant.grasp}

#include <array>
#include <cstdint>
#include <string_view>

#include "pipeline/stage.h"
#include "stages/fusion/fusion_types.h"
#include "stages/plant/plant_model.h"
#include "stages/plant/plant_params.h"
#include "stages/plant/plant_types.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/supervisor/grasp_types.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

/// The tactile array parameters PlantSim gives finger `finger`'s TactileSimModel.
TactileSimParams PlantTactileParams(const PlantParams& p, int finger);

class PlantSim final : public StageOf<PlantSim> {
 public:
  using Params = PlantParams;
  static constexpr std::string_view kKind = "PlantSim";
  static constexpr std::string_view kDoc =
      "closed-loop plant: velocity-controlled arm, two-finger gripper with tactile arrays, "
      "object on an F/T mount; exact truth";

  explicit PlantSim(const Params& p);
  std::int64_t period_ns() const override { return period_ns_; }
  void Process() override;

  const PlantModel& model() const { return model_; }
  const TactileSimModel& tactile_model(int finger) const { return tactile_[finger]; }

  InputPort<Twist> twist{*this, "twist", InputMode::kLatest, true};
  InputPort<PlantCommand> gripper{*this, "gripper", InputMode::kLatest, true};
  InputPort<GripperCommand> grasp{*this, "grasp", InputMode::kLatest, true};
  OutputPort<TactileFrame> tactile_left{*this, "tactile_left"};
  OutputPort<TactileFrame> tactile_right{*this, "tactile_right"};
  OutputPort<ContactTruth> contact_truth_left{*this, "contact_truth_left"};
  OutputPort<ContactTruth> contact_truth_right{*this, "contact_truth_right"};
  OutputPort<PlantTruth> truth{*this, "truth"};
  OutputPort<SensorPose> sensor_pose_left{*this, "sensor_pose_left"};
  OutputPort<SensorPose> sensor_pose_right{*this, "sensor_pose_right"};
  OutputPort<MarkerPose> object_pose{*this, "object_pose"};

 private:
  void RenderTactile(int finger, double t_s);
  void RenderFace(int finger, double t_s);  ///< object: prism (exact face integrals)

  PlantModel model_;
  std::array<TactileSimModel, 2> tactile_;
  std::int64_t period_ns_;
  std::int64_t steps_ = -1;  ///< −1 before the first call
  std::array<TactileFrame, 2> frames_{};
  std::array<ContactTruth, 2> contact_truth_{};
  std::array<double, kMaxTaxels> face_forces_n_{};  ///< a prism face's taxel forces
  PlantTruth truth_;
  MarkerPose object_pose_;
  std::uint64_t last_bad_twist_seq_ = ~0ull;
  std::uint64_t last_bad_grasp_seq_ = ~0ull;
};

}  // namespace vtp
