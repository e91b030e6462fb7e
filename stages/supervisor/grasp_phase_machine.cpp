#include "stages/supervisor/grasp_phase_machine.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "pipeline/check.h"
#include "pipeline/config_error.h"

namespace vtp {
namespace {

bool Finite(double v) { return std::isfinite(v); }

constexpr std::array<double, 6> kZero{0, 0, 0, 0, 0, 0};
constexpr std::array<double, 6> kOne{1, 1, 1, 1, 1, 1};
constexpr std::array<double, 6> kMaintainTact{0, 0, 1, 1, 1, 0};
constexpr std::array<double, 6> kMaintainVis{1, 1, 0, 0, 0, 0};
constexpr std::array<double, 6> kGuardedTact{0, 0, 1, 0, 0, 0};
constexpr std::array<double, 6> kGuardedVis{1, 1, 0, 1, 1, 1};

/// "timeout in <phase>" without building a string at run time.
std::string_view TimeoutReason(FusionPhase phase) {
  switch (phase) {
    case FusionPhase::kApproach:
      return "timeout in approach";
    case FusionPhase::kMakeContact:
      return "timeout in make_contact";
    case FusionPhase::kReorient:
      return "timeout in reorient";
    case FusionPhase::kTwoFingerContact:
      return "timeout in two_finger_contact";
    case FusionPhase::kGraspForce:
      return "timeout in grasp_force";
    default:
      return "timeout";
  }
}

std::int64_t SecondsToNs(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

}  // namespace

std::string_view FusionPhaseName(FusionPhase phase) {
  switch (phase) {
    case FusionPhase::kNone:
      return "none";
    case FusionPhase::kApproach:
      return "approach";
    case FusionPhase::kMakeContact:
      return "make_contact";
    case FusionPhase::kReorient:
      return "reorient";
    case FusionPhase::kTwoFingerContact:
      return "two_finger_contact";
    case FusionPhase::kGraspForce:
      return "grasp_force";
    case FusionPhase::kMaintain:
      return "maintain";
    case FusionPhase::kManipulate:
      return "manipulate";
    case FusionPhase::kExplore:
      return "explore";
    case FusionPhase::kRelease:
      return "release";
    case FusionPhase::kDone:
      return "done";
  }
  return "unknown";
}

GraspPhaseMachine::GraspPhaseMachine(const GraspSupervisorParams& p) : p_(p) {
  ValidateParams(p_);
  mode_ = p_.mode == "optical"      ? Mode::kOptical
          : p_.mode == "manipulate" ? Mode::kManipulate
          : p_.mode == "explore"    ? Mode::kExplore
                                    : Mode::kGrasp;
  on_lost_ = p_.on_contact_lost == "release" ? OnLost::kRelease : OnLost::kMakeContact;
  desired_force_n_ = p_.desired_force_n;
}

PhaseEvent GraspPhaseMachine::Begin(std::int64_t t_ns, bool vision) {
  now_ns_ = t_ns;
  const bool approach = vision && mode_ != Mode::kOptical;
  return Enter(approach ? FusionPhase::kApproach : FusionPhase::kMakeContact,
               approach ? "start: vision connected" : "start: no vision", t_ns);
}

bool GraspPhaseMachine::OnContacts(int finger, const ContactSet& contacts) {
  VTP_CHECK(finger == 0 || finger == 1);
  if (contacts.count < 0 || contacts.count > ContactSet::kMaxContacts) return false;
  double sum = 0;
  double max_force = 0;
  double max_phi = 0;
  for (int i = 0; i < contacts.count; ++i) {
    const ContactSet::Contact& c = contacts.contacts[static_cast<std::size_t>(i)];
    if (!Finite(c.force_n) || !Finite(c.phi_rad)) return false;
    sum += c.force_n;
    if (i == 0 || c.force_n > max_force) {
      max_force = c.force_n;
      max_phi = c.phi_rad;
    }
  }
  FingerState& f = fingers_[static_cast<std::size_t>(finger)];
  f.seen = true;
  f.force_n = sum;
  f.max_force_n = max_force;
  f.max_phi_rad = max_phi;
  f.phi_rad = max_phi;
  f.in_contact = f.in_contact ? sum > p_.contact_threshold_n - p_.contact_hysteresis_n
                              : sum > p_.contact_threshold_n;
  f.over =
      f.over ? max_force > p_.over_force_n - p_.contact_hysteresis_n : max_force > p_.over_force_n;
  if (!f.in_contact) f.slipping = false;
  return true;
}

void GraspPhaseMachine::OnTactileEvent(int finger, const TactileEvent& event) {
  VTP_CHECK(finger == 0 || finger == 1);
  FingerState& f = fingers_[static_cast<std::size_t>(finger)];
  switch (event.kind) {
    case TactileEvent::Kind::kContactMade:
      f.in_contact = true;
      if (Finite(event.force_n)) f.force_n = std::max(f.force_n, event.force_n);
      break;
    case TactileEvent::Kind::kContactBroken:
      f.in_contact = false;
      f.slipping = false;
      break;
    case TactileEvent::Kind::kSlipStarted:
      f.slipping = true;
      slip_pending_ = true;
      break;
    case TactileEvent::Kind::kSlipEnded:
      // Another track of the same array may still slip: the flags say.
      f.slipping = (event.flags & kFlagSlip) != 0;
      break;
    case TactileEvent::Kind::kOver:
      f.over = true;
      break;
  }
}

void GraspPhaseMachine::OnVisualConverged(bool converged, double error_norm) {
  converged_ = converged;
  if (Finite(error_norm)) visual_error_norm_ = error_norm;
}

PhaseEvent GraspPhaseMachine::Enter(FusionPhase to, std::string_view reason, std::int64_t t_ns) {
  PhaseEvent e;
  e.from = phase_;
  e.to = to;
  e.reason.assign(reason);
  e.time_ns = t_ns;
  phase_ = to;
  phase_entered_ns_ = t_ns;
  settled_since_ns_ = -1;
  return e;
}

FusionPhase GraspPhaseMachine::HoldPhase() const {
  switch (mode_) {
    case Mode::kManipulate:
      return FusionPhase::kManipulate;
    case Mode::kExplore:
      return FusionPhase::kExplore;
    default:
      return FusionPhase::kMaintain;
  }
}

void GraspPhaseMachine::Projectors(FusionPhase phase, std::array<double, 6>& p_tact,
                                   std::array<double, 6>& p_vis) {
  switch (phase) {
    case FusionPhase::kApproach:
    case FusionPhase::kManipulate:
      p_tact = kZero;
      p_vis = kOne;
      return;
    case FusionPhase::kMakeContact:
      p_tact = kGuardedTact;
      p_vis = kGuardedVis;
      return;
    case FusionPhase::kReorient:
    case FusionPhase::kTwoFingerContact:
    case FusionPhase::kGraspForce:
    case FusionPhase::kMaintain:
    case FusionPhase::kExplore:
      p_tact = kMaintainTact;
      p_vis = kMaintainVis;
      return;
    case FusionPhase::kNone:
    case FusionPhase::kRelease:
    case FusionPhase::kDone:
      p_tact = kZero;
      p_vis = kZero;
      return;
  }
}

double GraspPhaseMachine::Clamp(double v) const {
  return std::clamp(v, -p_.max_speed_m_s, p_.max_speed_m_s);
}

void GraspPhaseMachine::Compose(double c1_m_s, double c2_m_s, GripperCommand& command) const {
  command.finger_closing_m_s = {c1_m_s, c2_m_s};
  command.v_tool_m_s = 0.5 * (c1_m_s - c2_m_s);
  command.v_gripper_m_s = -0.5 * (c1_m_s + c2_m_s);
}

void GraspPhaseMachine::TwoFingerLaw(double f1_n, double f2_n, GripperCommand& command) const {
  Compose(Clamp(p_.finger1_gain_m_s_per_n * (p_.two_finger_force_n - f1_n)),
          Clamp(p_.finger2_gain_m_s_per_n * (p_.two_finger_force_n - f2_n)), command);
}

void GraspPhaseMachine::GraspForceLaw(double f1_n, double f2_n, GripperCommand& command) const {
  const double c = Clamp(p_.grasp_gain_m_s_per_n * (desired_force_n_ - 0.5 * (f1_n + f2_n)));
  Compose(c, c, command);
}

std::optional<PhaseEvent> GraspPhaseMachine::Step(std::int64_t t_ns, FusionState& state,
                                                  GripperCommand& command) {
  std::optional<PhaseEvent> event;
  if (!begun()) {
    event = Begin(t_ns, false);
  } else {
    now_ns_ = std::max(now_ns_, t_ns);
    event = mode_ == Mode::kOptical ? OpticalTransition(now_ns_) : Transition(now_ns_);
  }
  command = GripperCommand{};
  if (mode_ == Mode::kOptical) {
    OpticalCommand(now_ns_, command);
  } else {
    Command(command);
  }
  command.phase = phase_;
  command.finger_force_n = {fingers_[0].force_n, fingers_[1].force_n};
  command.desired_force_n = desired_force_n_;

  state = FusionState{};
  state.phase = phase_;
  state.phase_entered_ns = phase_entered_ns_;
  Projectors(phase_, state.p_tact_diagonal, state.p_vis_diagonal);
  state.tactile_priority = phase_ != FusionPhase::kApproach && phase_ != FusionPhase::kManipulate;
  state.visual_error_norm = visual_error_norm_;
  const double f_avg = 0.5 * (fingers_[0].force_n + fingers_[1].force_n);
  if (phase_ == FusionPhase::kReorient) {
    state.tactile_error_norm =
        std::abs(fingers_[0].in_contact || !fingers_[1].in_contact ? fingers_[0].phi_rad
                                                                   : fingers_[1].phi_rad);
  } else if (phase_ == FusionPhase::kTwoFingerContact) {
    state.tactile_error_norm = std::abs(p_.two_finger_force_n - f_avg);
  } else if (phase_ == FusionPhase::kGraspForce || phase_ == HoldPhase()) {
    state.tactile_error_norm = std::abs(desired_force_n_ - f_avg);
  }
  return event;
}

std::optional<PhaseEvent> GraspPhaseMachine::Transition(std::int64_t t_ns) {
  const std::int64_t elapsed_ns = t_ns - phase_entered_ns_;
  const bool before_hold =
      phase_ == FusionPhase::kApproach || phase_ == FusionPhase::kMakeContact ||
      phase_ == FusionPhase::kReorient || phase_ == FusionPhase::kTwoFingerContact ||
      phase_ == FusionPhase::kGraspForce;
  if (p_.phase_timeout_s > 0 && elapsed_ns > SecondsToNs(p_.phase_timeout_s)) {
    if (before_hold) {
      return Enter(FusionPhase::kRelease, TimeoutReason(phase_), t_ns);
    }
    if (phase_ == FusionPhase::kRelease)
      return Enter(FusionPhase::kDone, "timeout in release", t_ns);
  }
  const auto lost = [&]() {
    const char* reason =
        fingers_[0].in_contact ? "contact lost: finger 2" : "contact lost: finger 1";
    return Enter(on_lost_ == OnLost::kRelease ? FusionPhase::kRelease : FusionPhase::kMakeContact,
                 reason, t_ns);
  };
  switch (phase_) {
    case FusionPhase::kApproach:
      if (converged_) return Enter(FusionPhase::kMakeContact, "visual servo converged", t_ns);
      if (AnyContact()) return Enter(FusionPhase::kMakeContact, "contact during approach", t_ns);
      return std::nullopt;
    case FusionPhase::kMakeContact:
      if (AnyContact()) {
        return Enter(FusionPhase::kReorient,
                     fingers_[0].in_contact ? "contact: finger 1" : "contact: finger 2", t_ns);
      }
      return std::nullopt;
    case FusionPhase::kReorient: {
      if (!AnyContact()) return Enter(FusionPhase::kMakeContact, "contact lost in reorient", t_ns);
      const double phi = fingers_[0].in_contact ? fingers_[0].phi_rad : fingers_[1].phi_rad;
      if (std::abs(phi) < p_.phi_threshold_rad) {
        return Enter(FusionPhase::kTwoFingerContact, "phi within threshold", t_ns);
      }
      return std::nullopt;
    }
    case FusionPhase::kTwoFingerContact:
      if (!AnyContact()) {
        return Enter(FusionPhase::kMakeContact, "contact lost in two-finger contact", t_ns);
      }
      if (BothContact()) {
        const double tol = p_.force_tolerance * p_.two_finger_force_n;
        if (std::abs(fingers_[0].force_n - p_.two_finger_force_n) <= tol &&
            std::abs(fingers_[1].force_n - p_.two_finger_force_n) <= tol) {
          return Enter(FusionPhase::kGraspForce, "both fingers at the contact force", t_ns);
        }
      }
      return std::nullopt;
    case FusionPhase::kGraspForce: {
      if (!BothContact()) return lost();
      const double f_avg = 0.5 * (fingers_[0].force_n + fingers_[1].force_n);
      if (std::abs(f_avg - desired_force_n_) <= p_.force_tolerance * desired_force_n_) {
        if (settled_since_ns_ < 0) settled_since_ns_ = t_ns;
        if (t_ns - settled_since_ns_ >= SecondsToNs(p_.settle_s)) {
          return Enter(HoldPhase(), "grasp force within tolerance", t_ns);
        }
      } else {
        settled_since_ns_ = -1;
      }
      return std::nullopt;
    }
    case FusionPhase::kMaintain:
    case FusionPhase::kManipulate:
    case FusionPhase::kExplore:
      if (!BothContact()) return lost();
      if (slip_pending_) {
        // A slip while holding: squeeze harder, within F_H.
        desired_force_n_ = std::min(desired_force_n_ + p_.slip_force_step_n,
                                    p_.over_force_n - p_.contact_hysteresis_n);
        slip_pending_ = false;
      }
      if (p_.hold_s > 0 && elapsed_ns >= SecondsToNs(p_.hold_s)) {
        return Enter(FusionPhase::kRelease, "hold time over", t_ns);
      }
      return std::nullopt;
    case FusionPhase::kRelease:
      if (!AnyContact()) return Enter(FusionPhase::kDone, "released", t_ns);
      return std::nullopt;
    case FusionPhase::kNone:
    case FusionPhase::kDone:
      return std::nullopt;
  }
  return std::nullopt;
}

void GraspPhaseMachine::Command(GripperCommand& command) const {
  const double f1 = fingers_[0].force_n;
  const double f2 = fingers_[1].force_n;
  switch (phase_) {
    case FusionPhase::kMakeContact:
      command.approach_speed_m_s = AnyContact() ? 0.0 : Clamp(p_.approach_speed_m_s);
      break;
    case FusionPhase::kReorient: {
      const double phi = fingers_[0].in_contact ? fingers_[0].phi_rad : fingers_[1].phi_rad;
      command.roll_rad_s =
          std::clamp(-p_.roll_gain_per_s * phi, -p_.max_roll_rad_s, p_.max_roll_rad_s);
      break;
    }
    case FusionPhase::kTwoFingerContact: {
      TwoFingerLaw(f1, f2, command);
      // A finger not yet touching closes at least at the guarded-move speed: K_i·F_c
      // alone would take seconds to cross the gap.
      std::array<double, 2> c = command.finger_closing_m_s;
      for (std::size_t i = 0; i < 2; ++i) {
        if (!fingers_[i].in_contact) c[i] = std::max(c[i], Clamp(p_.approach_speed_m_s));
      }
      Compose(c[0], c[1], command);
      break;
    }
    case FusionPhase::kGraspForce:
    case FusionPhase::kMaintain:
    case FusionPhase::kManipulate:
    case FusionPhase::kExplore:
      GraspForceLaw(f1, f2, command);
      break;
    case FusionPhase::kRelease:
      Compose(-Clamp(p_.release_speed_m_s), -Clamp(p_.release_speed_m_s), command);
      break;
    case FusionPhase::kDone:
      command.stop = true;
      break;
    case FusionPhase::kNone:
    case FusionPhase::kApproach:
      break;
  }
  if (fingers_[0].over || fingers_[1].over) {
    // OVER: no finger may close further.
    Compose(std::min(command.finger_closing_m_s[0], 0.0),
            std::min(command.finger_closing_m_s[1], 0.0), command);
  }
}

std::optional<PhaseEvent> GraspPhaseMachine::OpticalTransition(std::int64_t t_ns) {
  UpdateOpticalState(t_ns);
  const std::int64_t elapsed_ns = t_ns - phase_entered_ns_;
  const bool at_fl =
      fingers_[0].force_n >= p_.touch_force_n && fingers_[1].force_n >= p_.touch_force_n;
  if (p_.phase_timeout_s > 0 && elapsed_ns > SecondsToNs(p_.phase_timeout_s)) {
    if (phase_ == FusionPhase::kMakeContact || phase_ == FusionPhase::kTwoFingerContact) {
      return Enter(FusionPhase::kRelease, TimeoutReason(phase_), t_ns);
    }
    if (phase_ == FusionPhase::kRelease)
      return Enter(FusionPhase::kDone, "timeout in release", t_ns);
  }
  switch (phase_) {
    case FusionPhase::kMakeContact:
      if (AnyContact()) {
        return Enter(FusionPhase::kTwoFingerContact,
                     fingers_[0].in_contact ? "MOVE: finger 1 touched" : "MOVE: finger 2 touched",
                     t_ns);
      }
      return std::nullopt;
    case FusionPhase::kTwoFingerContact:
      if (!AnyContact()) return Enter(FusionPhase::kMakeContact, "SEARCH: contact lost", t_ns);
      if (at_fl) {
        touch_since_ns_ = t_ns;
        touch_force_n_ = 0.5 * (fingers_[0].force_n + fingers_[1].force_n);
        return Enter(FusionPhase::kMaintain, "TOUCH: both fingers at F_L", t_ns);
      }
      return std::nullopt;
    case FusionPhase::kMaintain:
      if (!AnyContact()) return Enter(FusionPhase::kMakeContact, "SEARCH: contact lost", t_ns);
      if (p_.hold_s > 0 && elapsed_ns >= SecondsToNs(p_.hold_s)) {
        return Enter(FusionPhase::kRelease, "hold time over", t_ns);
      }
      return std::nullopt;
    case FusionPhase::kRelease:
      if (!AnyContact()) return Enter(FusionPhase::kDone, "released", t_ns);
      return std::nullopt;
    default:
      return std::nullopt;
  }
}

void GraspPhaseMachine::UpdateOpticalState(std::int64_t t_ns) {
  if (slip_pending_) {
    repush_until_ns_ = t_ns + SecondsToNs(p_.repush_s);
    slip_pending_ = false;
  }
  if (phase_ == FusionPhase::kMaintain && stiffness_ == StiffnessClass::kUnknown &&
      touch_since_ns_ >= 0 && t_ns - touch_since_ns_ >= SecondsToNs(p_.stiffness_dt_s)) {
    const double df = 0.5 * (fingers_[0].force_n + fingers_[1].force_n) - touch_force_n_;
    stiffness_ = df < p_.soft_df_n ? StiffnessClass::kSoft : StiffnessClass::kHard;
  }
}

void GraspPhaseMachine::OpticalCommand(std::int64_t t_ns, GripperCommand& command) {
  const bool over = fingers_[0].over || fingers_[1].over;
  const bool slipping = fingers_[0].slipping || fingers_[1].slipping || t_ns < repush_until_ns_;
  std::uint32_t flags = 0;
  if (!AnyContact()) flags |= kFlagSearch;
  if (AnyContact()) flags |= kFlagTouch;
  if (slipping) flags |= kFlagSlip;
  if (over) flags |= kFlagOver;
  if (over || phase_ == FusionPhase::kDone) {
    command.stop = true;
    flags_ = flags;
    command.flags = flags;
    return;
  }
  std::array<double, 2> c{0, 0};
  if (phase_ == FusionPhase::kRelease) {
    c = {-Clamp(p_.release_speed_m_s), -Clamp(p_.release_speed_m_s)};
  } else {
    // The stiffness probe keeps pushing through Δt after TOUCH (ΔF needs motion).
    const bool probing = phase_ == FusionPhase::kMaintain && stiffness_ == StiffnessClass::kUnknown;
    for (std::size_t i = 0; i < 2; ++i) {
      const FingerState& f = fingers_[i];
      if (!f.in_contact) {
        c[i] = Clamp(p_.search_speed_m_s);
      } else if (f.force_n < p_.touch_force_n || probing) {
        c[i] = Clamp(p_.move_speed_m_s);
      }
    }
    if (slipping) {
      const std::size_t k = fingers_[1].max_force_n > fingers_[0].max_force_n ? 1 : 0;
      const double scale = stiffness_ == StiffnessClass::kSoft ? p_.soft_repush_scale : 1.0;
      const double speed = Clamp(p_.repush_speed_m_s * scale);
      const double phi = fingers_[k].max_phi_rad;
      command.repush_finger = static_cast<std::int32_t>(k);
      command.repush_m_s = Eigen::Vector3d(std::sin(phi), 0, std::cos(phi)) * speed;
      c[k] += speed * std::cos(phi);
    }
  }
  if (c[0] > 0 || c[1] > 0) flags |= kFlagMove;
  Compose(c[0], c[1], command);
  flags_ = flags;
  command.flags = flags;
}

}  // namespace vtp
