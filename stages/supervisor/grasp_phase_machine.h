#pragma once
/// @file
/// GraspPhaseMachine: the grasp supervisor's pure algorithm (all three papers; docs/fusion.md).
///
/// Modes grasp, manipulate, explore (the grasping paper's primitives under the framework
/// paper's projectors):
///   approach → make contact → reorient → two-finger contact → grasp force →
///   maintain (grasp) | manipulate | explore → release → done
///  - approach: vision drives (P_tact = 0, P_vis = 1) until the image servo reports
///    convergence (ServoEvent kConverged or ServoStatus.converged: its speed stayed below
///    the 0.5 mm/s switch in all axes). Skipped when no servo is connected.
///  - make contact: a guarded move at approach_speed_m_s until the sum of either array
///    exceeds contact_threshold_n, then stop (approach_speed_m_s = 0).
///  - reorient: roll about the contact centroid, roll = −roll_gain·φ (φ =
///    ContactSet::phi_rad of the finger in contact), until |φ| < phi_threshold_rad.
///  - two-finger contact: c_i = K_i (F_c − F_i) per finger (see grasp_types.h for the
///    v_tool / v_gripper composition and signs), F_c = two_finger_force_n, a light contact
///    force (a finger not yet touching closes at least at approach_speed_m_s), until
///    both fingers are in contact with |F_i − F_c| ≤ force_tolerance·F_c.
///    Balancing at F_c first is what lets the grasp-force law, which moves both fingers
///    alike, end with each finger (not just the average) near F_des.
///  - grasp force: v_tool = 0, closing K (F_des − F_avg) until |F_avg − F_des| ≤
///    force_tolerance·F_des has held for settle_s; then the mode's hold phase, which
///    keeps the grasp-force law running for hold_s (0: until the graph ends), then release.
///  - release: open at release_speed_m_s until neither array is in contact → done.
/// Projectors (vx, vy, vz, ωx, ωy, ωz): approach P_tact = 0, P_vis = 1; make contact
/// P_tact = diag(0,0,1,0,0,0), P_vis = diag(1,1,0,1,1,1); reorient, two-finger contact,
/// grasp force, maintain and explore the framework paper's maintain/adjust
/// P_tact = diag(0,0,1,1,1,0), P_vis = diag(1,1,0,0,0,0); manipulate P_tact = 0,
/// P_vis = 1 (contacts held fixed in the object frame); release and done both 0.
/// Contact per finger: the array's sum above contact_threshold_n (clears
/// contact_hysteresis_n below), or a ContactMade event; a ContactBroken event clears it
/// until the array's sum rises above the threshold again.
/// Bad orders and losses: contact lost in reorient or two-finger contact (both fingers)
/// → make contact; a finger lost in grasp force or a hold phase → make contact
/// (on_contact_lost: make_contact) or release (on_contact_lost: release); a phase over
/// phase_timeout_s → release; SLIP while holding raises F_des by slip_force_step_n (at
/// most to over_force_n); OVER (an event, or a force above over_force_n) forbids closing
/// (v_gripper ≥ 0) until the force clears. Events that do not fit the phase (a
/// convergence while grasping, SlipEnded without SlipStarted) change nothing.
///
/// Mode optical (the optical paper's flag analyzer and velocity generator; no vision):
///  - SEARCH (no finger touching): both fingers close at search_speed_m_s (phase make contact).
///  - MOVE (a finger touching, not both at F_L = touch_force_n): each finger under F_L
///    closes at move_speed_m_s, the other holds (phase two-finger contact).
///  - TOUCH (both at F_L): hold (phase maintain). The stiffness class is ΔF within
///    stiffness_dt_s after TOUCH: soft when ΔF < soft_df_n.
///  - SLIP (a SlipStarted event, until SlipEnded): re-push for at least repush_s: the
///    finger with the largest element force moves along that element's outward normal
///    at repush_speed_m_s (× soft_repush_scale when soft); see GripperCommand::repush_m_s.
///  - OVER (an event or a force above F_H = over_force_n): stop, every speed 0, until the
///    force falls below F_H − contact_hysteresis_n.
/// hold_s after TOUCH (0: forever) → release → done.

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "pipeline/params.h"
#include "stages/fusion/fusion_types.h"
#include "stages/supervisor/grasp_types.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

struct GraspSupervisorParams {
  std::string mode = "grasp";
  double desired_force_n = 1.0;
  double two_finger_force_n = 0.3;
  double force_tolerance = 0.05;
  double settle_s = 0.1;
  double contact_threshold_n = 0.1;
  double contact_hysteresis_n = 0.02;
  double phi_threshold_rad = 0.017453292519943295;  // 1°
  double finger1_gain_m_s_per_n = 0.005;
  double finger2_gain_m_s_per_n = 0.005;
  double grasp_gain_m_s_per_n = 0.005;
  double roll_gain_per_s = 2.0;
  double max_roll_rad_s = 0.5;
  double approach_speed_m_s = 0.005;
  double max_speed_m_s = 0.02;
  double release_speed_m_s = 0.005;
  double phase_timeout_s = 10;
  double hold_s = 0;
  std::string on_contact_lost = "make_contact";
  double slip_force_step_n = 0.1;
  double touch_force_n = 0.5;
  double over_force_n = 1.8;
  double search_speed_m_s = 0.005;
  double move_speed_m_s = 0.002;
  double repush_speed_m_s = 0.002;
  double repush_s = 0.05;
  double stiffness_dt_s = 0.1;
  double soft_df_n = 0.08;
  double soft_repush_scale = 0.5;

  template <class V>
  void Visit(V& v) {
    v("mode", mode, "grasp | manipulate | explore | optical")
        .OneOf({"grasp", "manipulate", "explore", "optical"});
    v("desired_force_n", desired_force_n, "F_des: grasp force per finger").Positive();
    v("two_finger_force_n", two_finger_force_n,
      "F_des of the two-finger contact law (grasp force then goes to desired_force_n)")
        .AboveField(contact_threshold_n, "contact_threshold_n");
    v("force_tolerance", force_tolerance, "grasp force reached within this fraction of F_des")
        .Above(0)
        .Below(1);
    v("settle_s", settle_s, "the force must stay within tolerance this long").NonNegative();
    v("contact_threshold_n", contact_threshold_n, "contact when an array's sum exceeds this")
        .Positive();
    v("contact_hysteresis_n", contact_hysteresis_n, "contact (and OVER) clear this far below")
        .NonNegative()
        .BelowField(contact_threshold_n, "contact_threshold_n")
        .BelowField(over_force_n, "over_force_n");
    v("phi_threshold_rad", phi_threshold_rad, "reorient until |phi| is below this").Positive();
    // The gains' unit is m/s per N, which the name's suffix (_per_n) would give as 1/N.
    const auto positive_gain = [](double k) { return std::isfinite(k) && k > 0; };
    v("finger1_gain_m_s_per_n", finger1_gain_m_s_per_n, "K_1 of v_1 = K_1 (F_des - F_1), m/s per N")
        .Satisfies("finite and > 0 m/s per N", positive_gain);
    v("finger2_gain_m_s_per_n", finger2_gain_m_s_per_n, "K_2 of v_2 = K_2 (F_des - F_2), m/s per N")
        .Satisfies("finite and > 0 m/s per N", positive_gain);
    v("grasp_gain_m_s_per_n", grasp_gain_m_s_per_n, "K of v_gripper = K (F_des - F_avg), m/s per N")
        .Satisfies("finite and > 0 m/s per N", positive_gain);
    v("roll_gain_per_s", roll_gain_per_s, "reorient: roll rate per radian of phi").NonNegative();
    v("max_roll_rad_s", max_roll_rad_s, "largest roll rate").Positive();
    v("approach_speed_m_s", approach_speed_m_s, "make contact: guarded move speed").Positive();
    v("max_speed_m_s", max_speed_m_s, "largest finger, tool and gripper speed").Positive();
    v("release_speed_m_s", release_speed_m_s, "release: opening speed of each finger").Positive();
    v("phase_timeout_s", phase_timeout_s,
      "a phase before the hold lasting longer releases; 0: none")
        .NonNegative();
    v("hold_s", hold_s, "time in maintain, manipulate, explore or TOUCH before release; 0: forever")
        .NonNegative();
    v("on_contact_lost", on_contact_lost, "a finger lost while grasping: make_contact | release")
        .OneOf({"make_contact", "release"});
    v("slip_force_step_n", slip_force_step_n, "grasp modes: F_des rises by this per slip")
        .NonNegative();
    v("touch_force_n", touch_force_n, "F_L: TOUCH at this force (optical mode)").Positive();
    v("over_force_n", over_force_n, "F_H: OVER above this force; stop")
        .AboveField(touch_force_n, "touch_force_n")
        .Satisfies("> desired_force_n unless mode is optical (OVER forbids closing)",
                   [this](double f) { return mode == "optical" || f > desired_force_n; });
    v("search_speed_m_s", search_speed_m_s, "optical SEARCH: closing speed of each finger")
        .Positive();
    v("move_speed_m_s", move_speed_m_s, "optical MOVE: closing speed of a finger under F_L")
        .Positive();
    v("repush_speed_m_s", repush_speed_m_s, "optical SLIP: re-push speed along the normal")
        .Positive();
    v("repush_s", repush_s, "optical SLIP: shortest re-push").NonNegative();
    v("stiffness_dt_s", stiffness_dt_s, "optical: dt after TOUCH at which dF classifies stiffness")
        .Positive();
    v("soft_df_n", soft_df_n, "optical: soft when the force rose less than this within dt")
        .NonNegative();
    v("soft_repush_scale", soft_repush_scale, "optical: re-push speed factor on a soft object")
        .Above(0)
        .AtMost(1);
  }
};

/// What the machine knows of one finger.
struct FingerState {
  double force_n = 0;  ///< sum of the array's contact forces
  bool in_contact = false;
  bool slipping = false;
  bool over = false;
  double phi_rad = 0;      ///< φ of the largest contact
  double max_force_n = 0;  ///< force of the largest element (contact)
  double max_phi_rad = 0;  ///< its φ (0 on a flat array)
  bool seen = false;       ///< a ContactSet has arrived
};

class GraspPhaseMachine {
 public:
  enum class Mode : std::uint8_t { kGrasp, kManipulate, kExplore, kOptical };
  enum class OnLost : std::uint8_t { kMakeContact, kRelease };

  explicit GraspPhaseMachine(const GraspSupervisorParams& p);

  /// Starts the machine at `t_ns`: approach when vision is connected, else make contact.
  /// Returns the first phase event (kNone → first phase).
  PhaseEvent Begin(std::int64_t t_ns, bool vision);
  bool begun() const { return phase_ != FusionPhase::kNone; }

  /// Finger `finger` (0 or 1) reported its contacts. False (and nothing changes) when
  /// the set is malformed: a count out of range or a non-finite force or angle.
  bool OnContacts(int finger, const ContactSet& contacts);
  /// A tactile event of finger `finger` (0 or 1).
  void OnTactileEvent(int finger, const TactileEvent& event);
  /// The image servo's convergence (ServoEvent kConverged / ServoStatus.converged).
  void OnVisualConverged(bool converged, double error_norm);

  /// One control step at `t_ns` (graph time; a time before the last step counts as the
  /// last): applies at most one transition, returns its event if any, and fills the
  /// state and the command of the phase after it.
  std::optional<PhaseEvent> Step(std::int64_t t_ns, FusionState& state, GripperCommand& command);

  FusionPhase phase() const { return phase_; }
  const FingerState& finger(int i) const { return fingers_[static_cast<std::size_t>(i)]; }
  StiffnessClass stiffness() const { return stiffness_; }
  std::uint32_t flags() const { return flags_; }
  double desired_force_n() const { return desired_force_n_; }

  /// The projector diagonals of a phase (the table above).
  static void Projectors(FusionPhase phase, std::array<double, 6>& p_tact,
                         std::array<double, 6>& p_vis);
  /// The two-finger law: c_i = K_i (F_c − F_i), composed into v_tool and v_gripper
  /// (grasp_types.h), each speed limited to max_speed_m_s.
  void TwoFingerLaw(double f1_n, double f2_n, GripperCommand& command) const;
  /// The grasp-force law: v_tool = 0, closing K (F_des − F_avg).
  void GraspForceLaw(double f1_n, double f2_n, GripperCommand& command) const;

 private:
  std::optional<PhaseEvent> Transition(std::int64_t t_ns);
  std::optional<PhaseEvent> OpticalTransition(std::int64_t t_ns);
  PhaseEvent Enter(FusionPhase to, std::string_view reason, std::int64_t t_ns);
  void Command(GripperCommand& command) const;
  void Compose(double c1_m_s, double c2_m_s, GripperCommand& command) const;
  void OpticalCommand(std::int64_t t_ns, GripperCommand& command);
  FusionPhase HoldPhase() const;
  void UpdateOpticalState(std::int64_t t_ns);
  bool AnyContact() const { return fingers_[0].in_contact || fingers_[1].in_contact; }
  bool BothContact() const { return fingers_[0].in_contact && fingers_[1].in_contact; }
  double Clamp(double v) const;

  GraspSupervisorParams p_;
  Mode mode_ = Mode::kGrasp;
  OnLost on_lost_ = OnLost::kMakeContact;
  FusionPhase phase_ = FusionPhase::kNone;
  std::int64_t phase_entered_ns_ = 0;
  std::int64_t now_ns_ = 0;
  std::array<FingerState, 2> fingers_{};
  bool converged_ = false;
  double visual_error_norm_ = 0;
  std::int64_t settled_since_ns_ = -1;
  double desired_force_n_ = 0;
  bool slip_pending_ = false;  // grasp modes: a SlipStarted not yet acted on
  // Optical mode.
  std::uint32_t flags_ = kFlagSearch;
  std::int64_t touch_since_ns_ = -1;
  double touch_force_n_ = 0;
  StiffnessClass stiffness_ = StiffnessClass::kUnknown;
  std::int64_t repush_until_ns_ = -1;
};

}  // namespace vtp
