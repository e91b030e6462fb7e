#pragma once
/// @file
/// ServoFloatGrasp: the grasping paper's baseline ("servo float"), a wrist-force
/// compliance grasp for PlantSim. After the visual approach has converged, the gripper
/// closes both fingers at closing_speed_m_s; the arm complies with the wrist force
/// (v_tool = −compliance_gain · the fingers' net force on the object along the grasp axis,
/// low-passed with wrist_filter_s), and once both fingers touch, the gripper holds
/// F_des on their average force (closing K (F_des − F_avg)). The forces are the plant's
/// exact ones: an ideal wrist sensor and gripper force loop, so the baseline is not
/// handicapped by sensing. Outputs the same GripperCommand and FusionState the grasp
/// supervisor does (vision: all axes during the approach, then x, y of S only).
///
/// Ports: in `truth` (PlantTruth, queue: one step each), `servo` (ServoStatus, latest,
/// optional: without it the grasp starts at once); out `grasp` (GripperCommand), `state`
/// (FusionState).
///
///   baseline:
///     kind: ServoFloatGrasp
///     params: {closing_speed_m_s: 0.005, compliance_gain_m_s_per_n: 0.005,
///              desired_force_n: 1.0}

#include <string_view>

#include <Eigen/Core>

#include "pipeline/stage.h"
#include "stages/fusion/fusion_types.h"
#include "stages/plant/plant_types.h"
#include "stages/supervisor/grasp_types.h"
#include "stages/vision/servo_types.h"

namespace vtp {

struct ServoFloatParams {
  double closing_speed_m_s = 0.005;
  double compliance_gain_m_s_per_n = 0.005;
  double desired_force_n = 1.0;
  double force_gain_m_s_per_n = 0.005;
  double wrist_filter_s = 0.02;
  double max_speed_m_s = 0.02;

  template <class V>
  void Visit(V& v) {
    v("closing_speed_m_s", closing_speed_m_s, "each finger closes at this until both touch")
        .Positive();
    v("compliance_gain_m_s_per_n", compliance_gain_m_s_per_n,
      "arm compliance: tool speed per newton of net finger force along the grasp axis")
        .NonNegative();
    v("desired_force_n", desired_force_n, "F_des: grasp force per finger").Positive();
    v("force_gain_m_s_per_n", force_gain_m_s_per_n, "K of v_gripper = K (F_des - F_avg)")
        .Positive();
    v("wrist_filter_s", wrist_filter_s, "time constant of the wrist force low-pass").NonNegative();
    v("max_speed_m_s", max_speed_m_s, "largest tool and finger speed").Positive();
  }
};

class ServoFloatGrasp final : public StageOf<ServoFloatGrasp> {
 public:
  using Params = ServoFloatParams;
  static constexpr std::string_view kKind = "ServoFloatGrasp";
  static constexpr std::string_view kDoc =
      "baseline grasp (servo float): close, comply with the wrist force, hold F_des";

  explicit ServoFloatGrasp(const Params& p);
  void Process() override;

  InputPort<PlantTruth> truth{*this, "truth"};
  InputPort<ServoStatus> servo{*this, "servo", InputMode::kLatest, true};
  OutputPort<GripperCommand> grasp{*this, "grasp"};
  OutputPort<FusionState> state{*this, "state"};

 private:
  void Step(const PlantTruth& t, std::int64_t origin_ns);

  Params p_;
  Message<PlantTruth> in_;
  bool grasping_ = false;
  double wrist_n_ = 0;  ///< filtered net finger force along the grasp axis
  double last_time_s_ = -1;
};

}  // namespace vtp
