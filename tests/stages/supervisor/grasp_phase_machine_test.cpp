#include "stages/supervisor/grasp_phase_machine.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "tests/testing/expect_config_error.h"

namespace vtp {
namespace {

constexpr std::int64_t kStepNs = 4'000'000;  // 250 Hz control
constexpr std::array<double, 6> kZero{0, 0, 0, 0, 0, 0};
constexpr std::array<double, 6> kOne{1, 1, 1, 1, 1, 1};
constexpr std::array<double, 6> kMaintainTact{0, 0, 1, 1, 1, 0};
constexpr std::array<double, 6> kMaintainVis{1, 1, 0, 0, 0, 0};

/// A ContactSet of one contact (none when force is 0).
ContactSet Contact(double force_n, double phi_rad = 0) {
  ContactSet s;
  if (force_n > 0) {
    s.count = 1;
    s.contacts[0].force_n = force_n;
    s.contacts[0].phi_rad = phi_rad;
  }
  return s;
}

TactileEvent Event(TactileEvent::Kind kind, std::uint32_t flags = 0) {
  TactileEvent e;
  e.kind = kind;
  e.flags = flags;
  return e;
}

/// Drives a machine step by step and records the phase changes.
struct Driver {
  explicit Driver(const GraspSupervisorParams& p) : machine(p) {}
  void Step() {
    t_ns += kStepNs;
    if (auto e = machine.Step(t_ns, state, command)) events.push_back(*e);
  }
  void StepFor(double s) {
    const std::int64_t end = t_ns + std::llround(s * 1e9);
    while (t_ns < end) Step();
  }
  void Contacts(double f1, double f2, double phi1 = 0, double phi2 = 0) {
    ASSERT_TRUE(machine.OnContacts(0, Contact(f1, phi1)));
    ASSERT_TRUE(machine.OnContacts(1, Contact(f2, phi2)));
  }
  GraspPhaseMachine machine;
  std::int64_t t_ns = 0;
  FusionState state;
  GripperCommand command;
  std::vector<PhaseEvent> events;
};

TEST(GraspPhaseMachine, ScriptedSequenceWalksEveryPhaseWithItsProjectors) {
  GraspSupervisorParams p;
  p.hold_s = 0.5;
  Driver d(p);
  d.events.push_back(d.machine.Begin(0, /*vision=*/true));
  d.Step();
  EXPECT_EQ(d.state.phase, FusionPhase::kApproach);
  EXPECT_EQ(d.state.p_tact_diagonal, kZero);
  EXPECT_EQ(d.state.p_vis_diagonal, kOne);
  EXPECT_EQ(d.command.approach_speed_m_s, 0);  // vision drives the arm

  d.machine.OnVisualConverged(true, 0.8);
  d.Step();
  EXPECT_EQ(d.state.phase, FusionPhase::kMakeContact);
  EXPECT_EQ(d.state.p_tact_diagonal, (std::array<double, 6>{0, 0, 1, 0, 0, 0}));
  EXPECT_EQ(d.state.p_vis_diagonal, (std::array<double, 6>{1, 1, 0, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(d.command.approach_speed_m_s, p.approach_speed_m_s);
  EXPECT_DOUBLE_EQ(d.state.visual_error_norm, 0.8);

  d.Contacts(0.05, 0);  // below the threshold: keep moving
  d.Step();
  EXPECT_EQ(d.state.phase, FusionPhase::kMakeContact);
  d.Contacts(0.2, 0, 0.1);  // finger 1 touches; φ = 0.1 rad
  d.Step();
  EXPECT_EQ(d.state.phase, FusionPhase::kReorient);
  EXPECT_EQ(d.state.p_tact_diagonal, kMaintainTact);
  EXPECT_EQ(d.state.p_vis_diagonal, kMaintainVis);
  EXPECT_DOUBLE_EQ(d.command.roll_rad_s, -p.roll_gain_per_s * 0.1);
  EXPECT_DOUBLE_EQ(d.state.tactile_error_norm, 0.1);

  d.Contacts(0.2, 0, 0.01);  // |φ| = 0.57° < 1°
  d.Step();
  EXPECT_EQ(d.state.phase, FusionPhase::kTwoFingerContact);
  EXPECT_EQ(d.state.p_tact_diagonal, kMaintainTact);
  // c_1 = K_1 (F_c − F_1); finger 2, not touching, closes at the guarded-move speed.
  EXPECT_DOUBLE_EQ(d.command.finger_closing_m_s[0],
                   p.finger1_gain_m_s_per_n * (p.two_finger_force_n - 0.2));
  EXPECT_DOUBLE_EQ(d.command.finger_closing_m_s[1], p.approach_speed_m_s);

  d.Contacts(0.3, 0.2);  // both in contact, finger 2 not yet at F_c
  d.Step();
  EXPECT_EQ(d.state.phase, FusionPhase::kTwoFingerContact);
  d.Contacts(0.3, 0.295);
  d.Step();
  EXPECT_EQ(d.state.phase, FusionPhase::kGraspForce);
  EXPECT_EQ(d.state.p_tact_diagonal, kMaintainTact);
  EXPECT_EQ(d.state.p_vis_diagonal, kMaintainVis);
  EXPECT_LT(d.command.v_gripper_m_s, 0);  // closing toward F_des
  EXPECT_EQ(d.command.v_tool_m_s, 0);

  d.Contacts(1.01, 0.99);  // within 5 %: must hold for settle_s
  d.Step();
  EXPECT_EQ(d.state.phase, FusionPhase::kGraspForce);
  d.StepFor(p.settle_s);
  EXPECT_EQ(d.state.phase, FusionPhase::kMaintain);
  EXPECT_EQ(d.state.p_tact_diagonal, kMaintainTact);
  EXPECT_EQ(d.state.p_vis_diagonal, kMaintainVis);

  d.StepFor(p.hold_s);
  EXPECT_EQ(d.state.phase, FusionPhase::kRelease);
  EXPECT_EQ(d.state.p_tact_diagonal, kZero);
  EXPECT_EQ(d.state.p_vis_diagonal, kZero);
  EXPECT_GT(d.command.v_gripper_m_s, 0);  // opening

  d.Contacts(0, 0);
  d.Step();
  EXPECT_EQ(d.state.phase, FusionPhase::kDone);
  EXPECT_TRUE(d.command.stop);

  const std::vector<FusionPhase> expected = {
      FusionPhase::kApproach,         FusionPhase::kMakeContact, FusionPhase::kReorient,
      FusionPhase::kTwoFingerContact, FusionPhase::kGraspForce,  FusionPhase::kMaintain,
      FusionPhase::kRelease,          FusionPhase::kDone};
  ASSERT_EQ(d.events.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(d.events[i].to, expected[i]) << i;
    EXPECT_EQ(d.events[i].from, i == 0 ? FusionPhase::kNone : expected[i - 1]) << i;
    EXPECT_FALSE(d.events[i].reason.empty());
    if (i > 0) {
      EXPECT_GE(d.events[i].time_ns, d.events[i - 1].time_ns);
    }
  }
  EXPECT_EQ(d.events[1].reason.view(), "visual servo converged");
  EXPECT_EQ(d.events[2].reason.view(), "contact: finger 1");
}

/// Drives a fresh machine of `mode` to its hold phase.
FusionState HoldStateOf(const std::string& mode) {
  GraspSupervisorParams p;
  p.mode = mode;
  Driver d(p);
  d.Contacts(0.3, 0.3);
  d.Step();  // make contact
  d.Step();  // → reorient (contact)
  d.Step();  // → two-finger (φ = 0)
  d.Step();  // → grasp force (both at F_c)
  d.Contacts(1, 1);
  d.StepFor(p.settle_s + 0.01);
  return d.state;
}

TEST(GraspPhaseMachine, ManipulateAndExploreHoldWithTheirProjectors) {
  const FusionState manipulate = HoldStateOf("manipulate");
  EXPECT_EQ(manipulate.phase, FusionPhase::kManipulate);
  EXPECT_EQ(manipulate.p_tact_diagonal, kZero);
  EXPECT_EQ(manipulate.p_vis_diagonal, kOne);
  const FusionState explore = HoldStateOf("explore");
  EXPECT_EQ(explore.phase, FusionPhase::kExplore);
  EXPECT_EQ(explore.p_tact_diagonal, kMaintainTact);
  EXPECT_EQ(explore.p_vis_diagonal, kMaintainVis);
  EXPECT_EQ(HoldStateOf("grasp").phase, FusionPhase::kMaintain);
}

TEST(GraspPhaseMachine, TwoFingerLawSignsAndMagnitudes) {
  GraspSupervisorParams p;
  p.two_finger_force_n = 0.5;
  p.finger1_gain_m_s_per_n = 0.005;
  p.finger2_gain_m_s_per_n = 0.01;
  GraspPhaseMachine m(p);
  GripperCommand c;
  // Both light: c1 = 0.005·0.3 = 1.5 mm/s, c2 = 0.01·0.3 = 3 mm/s.
  m.TwoFingerLaw(0.2, 0.2, c);
  EXPECT_NEAR(c.finger_closing_m_s[0], 0.0015, 1e-12);
  EXPECT_NEAR(c.finger_closing_m_s[1], 0.003, 1e-12);
  EXPECT_NEAR(c.v_tool_m_s, -0.00075, 1e-12);     // (c1 − c2)/2: toward finger 1
  EXPECT_NEAR(c.v_gripper_m_s, -0.00225, 1e-12);  // −(c1 + c2)/2: closing
  // Finger 1 light, finger 2 pressing too hard: the tool shifts toward finger 2, the
  // opening stays.
  m.TwoFingerLaw(0.3, 0.6, c);  // c1 = 1 mm/s, c2 = −1 mm/s
  EXPECT_NEAR(c.v_tool_m_s, 0.001, 1e-12);
  EXPECT_NEAR(c.v_gripper_m_s, 0, 1e-12);
  // Both too hard: open.
  m.TwoFingerLaw(0.7, 0.7, c);
  EXPECT_GT(c.v_gripper_m_s, 0);
  // The plant's finger velocities are the fingers' closing speeds.
  m.TwoFingerLaw(0.1, 0.4, c);
  EXPECT_NEAR(c.v_tool_m_s - c.v_gripper_m_s, c.finger_closing_m_s[0], 1e-15);
  EXPECT_NEAR(c.v_tool_m_s + c.v_gripper_m_s, -c.finger_closing_m_s[1], 1e-15);
  // Saturation at max_speed_m_s.
  m.TwoFingerLaw(-1e3, 0.5, c);
  EXPECT_DOUBLE_EQ(c.finger_closing_m_s[0], p.max_speed_m_s);
}

TEST(GraspPhaseMachine, GraspForceLawSignsAndMagnitudes) {
  GraspSupervisorParams p;
  p.desired_force_n = 1.2;
  p.grasp_gain_m_s_per_n = 0.004;
  GraspPhaseMachine m(p);
  GripperCommand c;
  m.GraspForceLaw(0.4, 0.6, c);  // F_avg = 0.5: closing 0.004·0.7 = 2.8 mm/s
  EXPECT_NEAR(c.v_gripper_m_s, -0.0028, 1e-12);
  EXPECT_EQ(c.v_tool_m_s, 0);
  m.GraspForceLaw(1.5, 1.7, c);  // F_avg = 1.6: open at 1.6 mm/s
  EXPECT_NEAR(c.v_gripper_m_s, 0.0016, 1e-12);
  m.GraspForceLaw(1.2, 1.2, c);
  EXPECT_EQ(c.v_gripper_m_s, 0);
}

/// Two fingers as 1-D springs against a mounted object: F_i = k·max(0, penetration).
/// The tool's approach direction is +a here (it brings finger 1 to the object).
struct SpringPlant {
  double k_n_m = 500;   // fingertip pad stiffness
  double s1_m = -0.01;  // fingertip positions along a
  double s2_m = 0.012;
  double o1_m = -0.004;  // object faces (10 mm, off-centre)
  double o2_m = 0.006;
  double F1() const { return k_n_m * std::max(0.0, s1_m - o1_m); }
  double F2() const { return k_n_m * std::max(0.0, o2_m - s2_m); }
  void Apply(const GripperCommand& c, double dt_s) {
    const double tool = c.v_tool_m_s + c.approach_speed_m_s;
    s1_m += (tool - c.v_gripper_m_s) * dt_s;
    s2_m += (tool + c.v_gripper_m_s) * dt_s;
  }
};

TEST(GraspPhaseMachine, ClosedLoopOnSpringsReachesDesiredForceWithinFivePercent) {
  GraspSupervisorParams p;
  p.desired_force_n = 1.0;
  Driver d(p);
  SpringPlant plant;
  double peak_n = 0;
  double grasp_force_at_s = -1;
  for (int k = 0; k < 250 * 10; ++k) {
    d.Contacts(plant.F1(), plant.F2());
    d.Step();
    plant.Apply(d.command, kStepNs * 1e-9);
    peak_n = std::max({peak_n, plant.F1(), plant.F2()});
    if (grasp_force_at_s < 0 && d.state.phase == FusionPhase::kMaintain) {
      grasp_force_at_s = d.t_ns * 1e-9;
    }
  }
  ASSERT_EQ(d.state.phase, FusionPhase::kMaintain);
  const double e1 = std::abs(plant.F1() - p.desired_force_n) / p.desired_force_n;
  const double e2 = std::abs(plant.F2() - p.desired_force_n) / p.desired_force_n;
  EXPECT_LT(e1, 0.05);
  EXPECT_LT(e2, 0.05);
  EXPECT_LT(peak_n, 1.05 * p.desired_force_n);  // first-order laws: no overshoot
  std::printf("closed loop: maintain at %.2f s, F1 %.4f N, F2 %.4f N, peak %.4f N\n",
              grasp_force_at_s, plant.F1(), plant.F2(), peak_n);
  const std::vector<FusionPhase> expected = {FusionPhase::kMakeContact, FusionPhase::kReorient,
                                             FusionPhase::kTwoFingerContact,
                                             FusionPhase::kGraspForce, FusionPhase::kMaintain};
  ASSERT_EQ(d.events.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(d.events[i].to, expected[i]);
}

TEST(GraspPhaseMachine, ContactBrokenWhileGraspingGoesBackToMakeContactOrReleases) {
  for (const std::string lost : {"make_contact", "release"}) {
    GraspSupervisorParams p;
    p.on_contact_lost = lost;
    Driver d(p);
    d.Contacts(0.3, 0.3);
    for (int i = 0; i < 4; ++i) d.Step();
    ASSERT_EQ(d.state.phase, FusionPhase::kGraspForce);
    d.machine.OnTactileEvent(1, Event(TactileEvent::Kind::kContactBroken));
    d.Step();
    EXPECT_EQ(d.state.phase, lost == "release" ? FusionPhase::kRelease : FusionPhase::kMakeContact);
    EXPECT_EQ(d.events.back().reason.view(), "contact lost: finger 2");
  }
}

TEST(GraspPhaseMachine, TimeoutsRelease) {
  GraspSupervisorParams p;
  p.phase_timeout_s = 0.5;
  Driver d(p);
  d.StepFor(0.6);                                // no contact ever
  EXPECT_EQ(d.state.phase, FusionPhase::kDone);  // release, then nothing to let go
  ASSERT_GE(d.events.size(), 3u);
  EXPECT_EQ(d.events[1].reason.view(), "timeout in make_contact");
}

TEST(GraspPhaseMachine, SlipWhileHoldingRaisesTheForceAndOverForbidsClosing) {
  GraspSupervisorParams p;
  Driver d(p);
  d.Contacts(0.3, 0.3);
  for (int i = 0; i < 4; ++i) d.Step();
  d.Contacts(1, 1);
  d.StepFor(0.2);
  ASSERT_EQ(d.state.phase, FusionPhase::kMaintain);
  d.machine.OnTactileEvent(0, Event(TactileEvent::Kind::kSlipStarted, kFlagSlip));
  d.Step();
  EXPECT_DOUBLE_EQ(d.machine.desired_force_n(), p.desired_force_n + p.slip_force_step_n);
  EXPECT_LT(d.command.v_gripper_m_s, 0);  // squeezing toward the raised F_des
  d.machine.OnTactileEvent(0, Event(TactileEvent::Kind::kOver));
  d.Step();
  EXPECT_GE(d.command.v_gripper_m_s, 0);
  EXPECT_LE(d.command.finger_closing_m_s[0], 0);
}

TEST(GraspPhaseMachine, MalformedContactsAreRejected) {
  GraspPhaseMachine m({});
  ContactSet bad = Contact(1);
  bad.contacts[0].force_n = std::nan("");
  EXPECT_FALSE(m.OnContacts(0, bad));
  bad.count = ContactSet::kMaxContacts + 1;
  EXPECT_FALSE(m.OnContacts(1, bad));
  EXPECT_FALSE(m.finger(0).seen);
}

TEST(GraspPhaseMachine, RandomEventOrdersNeverBreakTheInvariants) {
  std::mt19937 rng(7);
  for (const std::string mode : {"grasp", "manipulate", "explore", "optical"}) {
    GraspSupervisorParams p;
    p.mode = mode;
    p.phase_timeout_s = 0.3;
    p.hold_s = 0.2;
    Driver d(p);
    d.events.push_back(d.machine.Begin(0, true));
    std::uniform_real_distribution<double> force(-0.2, 2.5);
    std::uniform_real_distribution<double> phi(-0.5, 0.5);
    std::uniform_int_distribution<int> pick(0, 9);
    for (int k = 0; k < 20000; ++k) {
      switch (pick(rng)) {
        case 0:
          d.machine.OnTactileEvent(pick(rng) % 2,
                                   Event(static_cast<TactileEvent::Kind>(pick(rng) % 5),
                                         pick(rng) % 2 ? std::uint32_t{kFlagSlip} : 0u));
          break;
        case 1:
          d.machine.OnVisualConverged(pick(rng) % 2 == 0, phi(rng));
          break;
        case 2:
          d.t_ns -= 2 * kStepNs;
          break;  // time going backwards
        default:
          d.Contacts(std::max(0.0, force(rng)), std::max(0.0, force(rng)), phi(rng), phi(rng));
      }
      d.Step();
      for (double v : d.state.p_tact_diagonal) EXPECT_TRUE(v == 0 || v == 1);
      for (double v : d.state.p_vis_diagonal) EXPECT_TRUE(v == 0 || v == 1);
      const GripperCommand& c = d.command;
      for (double v : {c.v_tool_m_s, c.v_gripper_m_s, c.finger_closing_m_s[0],
                       c.finger_closing_m_s[1], c.approach_speed_m_s}) {
        ASSERT_TRUE(std::isfinite(v));
        ASSERT_LE(std::abs(v), p.max_speed_m_s + 1e-12);
      }
      ASSERT_LE(std::abs(c.roll_rad_s), p.max_roll_rad_s);
      if (c.stop) {
        ASSERT_EQ(c.v_gripper_m_s, 0);
      }
    }
    // Every change is from the phase the previous one entered.
    for (std::size_t i = 1; i < d.events.size(); ++i) {
      ASSERT_EQ(d.events[i].from, d.events[i - 1].to) << mode << " " << i;
    }
    EXPECT_GT(d.events.size(), 3u) << mode;
  }
}

// ---- optical mode ----

GraspSupervisorParams Optical() {
  GraspSupervisorParams p;
  p.mode = "optical";
  return p;
}

TEST(GraspPhaseMachineOptical, FlagsSearchMoveTouchAndTheStiffnessProbe) {
  const GraspSupervisorParams p = Optical();
  Driver d(p);
  d.events.push_back(d.machine.Begin(0, true));  // no vision in optical mode
  EXPECT_EQ(d.machine.phase(), FusionPhase::kMakeContact);
  d.Step();
  EXPECT_EQ(d.command.flags, kFlagSearch | kFlagMove);
  EXPECT_DOUBLE_EQ(d.command.v_gripper_m_s, -p.search_speed_m_s);
  d.Contacts(0.3, 0);
  d.Step();
  EXPECT_EQ(d.state.phase, FusionPhase::kTwoFingerContact);
  EXPECT_EQ(d.command.flags, kFlagTouch | kFlagMove);
  EXPECT_DOUBLE_EQ(d.command.finger_closing_m_s[0], p.move_speed_m_s);
  EXPECT_DOUBLE_EQ(d.command.finger_closing_m_s[1], p.search_speed_m_s);
  d.Contacts(0.55, 0.52);
  d.Step();
  EXPECT_EQ(d.state.phase, FusionPhase::kMaintain);
  EXPECT_EQ(d.machine.stiffness(), StiffnessClass::kUnknown);
  EXPECT_DOUBLE_EQ(d.command.finger_closing_m_s[0], p.move_speed_m_s);  // probing ΔF
  d.Contacts(0.58, 0.55);                                               // ΔF = 0.03 N
  d.StepFor(p.stiffness_dt_s);
  EXPECT_EQ(d.machine.stiffness(), StiffnessClass::kSoft);
  EXPECT_EQ(d.command.finger_closing_m_s[0], 0);  // TOUCH: hold
  EXPECT_EQ(d.command.flags, kFlagTouch);
}

TEST(GraspPhaseMachineOptical, SlipRepushesAlongTheLargestElementsNormalAndOverStops) {
  GraspSupervisorParams p = Optical();
  Driver d(p);
  d.Contacts(0.6, 0.6);
  d.Step();  // begin: make contact (SEARCH)
  d.Step();  // MOVE
  d.Step();  // TOUCH
  ASSERT_EQ(d.state.phase, FusionPhase::kMaintain);
  d.Contacts(0.6, 0.9);  // hard: ΔF = 0.15 N
  d.StepFor(p.stiffness_dt_s + 0.01);
  ASSERT_EQ(d.machine.stiffness(), StiffnessClass::kHard);
  ASSERT_EQ(d.command.v_gripper_m_s, 0);

  // Finger 2 has two elements; the larger one sits at φ = 0.3 rad.
  ContactSet two;
  two.count = 2;
  two.contacts[0].force_n = 0.3;
  two.contacts[0].phi_rad = -0.2;
  two.contacts[1].force_n = 0.7;
  two.contacts[1].phi_rad = 0.3;
  ASSERT_TRUE(d.machine.OnContacts(1, two));
  ASSERT_TRUE(d.machine.OnContacts(0, Contact(0.6)));
  d.machine.OnTactileEvent(1, Event(TactileEvent::Kind::kSlipStarted, kFlagTouch | kFlagSlip));
  d.Step();
  EXPECT_TRUE(d.command.flags & kFlagSlip);
  EXPECT_EQ(d.command.repush_finger, 1);
  const double v = p.repush_speed_m_s;
  EXPECT_NEAR(d.command.repush_m_s.x(), v * std::sin(0.3), 1e-12);
  EXPECT_NEAR(d.command.repush_m_s.y(), 0, 1e-12);
  EXPECT_NEAR(d.command.repush_m_s.z(), v * std::cos(0.3), 1e-12);
  EXPECT_NEAR(d.command.finger_closing_m_s[1], v * std::cos(0.3), 1e-12);
  EXPECT_LT(d.command.v_gripper_m_s, 0);  // the re-push closes the grip
  // SlipEnded: the re-push lasts repush_s, then stops.
  d.machine.OnTactileEvent(1, Event(TactileEvent::Kind::kSlipEnded, kFlagTouch));
  d.StepFor(p.repush_s + 0.01);
  EXPECT_EQ(d.command.repush_finger, -1);
  EXPECT_EQ(d.command.v_gripper_m_s, 0);

  // OVER stops everything, even a slip's re-push.
  d.machine.OnTactileEvent(0, Event(TactileEvent::Kind::kSlipStarted, kFlagSlip));
  d.machine.OnTactileEvent(0, Event(TactileEvent::Kind::kOver, kFlagOver));
  d.Step();
  EXPECT_TRUE(d.command.stop);
  EXPECT_TRUE(d.command.flags & kFlagOver);
  EXPECT_EQ(d.command.repush_finger, -1);
  EXPECT_EQ(d.command.v_gripper_m_s, 0);
  EXPECT_EQ(d.command.v_tool_m_s, 0);
  ASSERT_TRUE(d.machine.OnContacts(0, Contact(1.9)));  // still above F_H
  d.Step();
  EXPECT_TRUE(d.command.stop);
  d.Contacts(1.0, 1.0);  // cleared
  d.Step();
  EXPECT_FALSE(d.command.stop);
}

TEST(GraspPhaseMachineOptical, SoftObjectsGetAGentlerRepush) {
  GraspSupervisorParams p = Optical();
  Driver d(p);
  d.Contacts(0.6, 0.6);
  d.Step();
  d.Step();
  d.StepFor(p.stiffness_dt_s + 0.01);  // ΔF = 0: soft
  ASSERT_EQ(d.machine.stiffness(), StiffnessClass::kSoft);
  d.machine.OnTactileEvent(0, Event(TactileEvent::Kind::kSlipStarted, kFlagSlip));
  d.Step();
  EXPECT_EQ(d.command.repush_finger, 0);
  EXPECT_NEAR(d.command.repush_m_s.norm(), p.repush_speed_m_s * p.soft_repush_scale, 1e-12);
}

/// The optical paper's cup, in one dimension: a soft cup (200 N/m) held by friction
/// (μ = 0.8) between the two springs of SpringPlant; water is poured in at 2 s, 3.5 s
/// and 5 s (60, 80 and 20 mL). The cup slips while its weight exceeds μ(F1 + F2); the
/// slip is reported as ShearSlip would (SlipStarted/SlipEnded on both arrays).
TEST(GraspPhaseMachineOptical, ClosedLoopCupSlipsAreStoppedByRepushWithoutCrushing) {
  GraspSupervisorParams p = Optical();
  p.repush_speed_m_s = 0.01;
  Driver d(p);
  SpringPlant plant;
  plant.k_n_m = 200;
  const double mu = 0.8;
  const double dt_s = kStepNs * 1e-9;
  bool slipping = false;
  int episodes = 0;
  double slip_started_s = 0;
  double longest_slip_s = 0;
  double peak_n = 0;
  double weight_n = 0;
  for (int k = 0; k < 250 * 7; ++k) {
    const double t_s = k * dt_s;
    weight_n = 0.04 + (t_s >= 2 ? 0.59 : 0) + (t_s >= 3.5 ? 0.78 : 0) + (t_s >= 5 ? 0.2 : 0);
    const bool held = d.machine.phase() == FusionPhase::kMaintain;
    const bool slip_now = held && weight_n > mu * (plant.F1() + plant.F2());
    if (slip_now != slipping) {
      const auto kind =
          slip_now ? TactileEvent::Kind::kSlipStarted : TactileEvent::Kind::kSlipEnded;
      const std::uint32_t flags = kFlagTouch | (slip_now ? std::uint32_t{kFlagSlip} : 0u);
      d.machine.OnTactileEvent(0, Event(kind, flags));
      d.machine.OnTactileEvent(1, Event(kind, flags));
      if (slip_now) {
        ++episodes;
        slip_started_s = t_s;
      } else {
        longest_slip_s = std::max(longest_slip_s, t_s - slip_started_s);
      }
      slipping = slip_now;
    }
    d.Contacts(plant.F1(), plant.F2());
    d.Step();
    plant.Apply(d.command, dt_s);
    peak_n = std::max({peak_n, plant.F1(), plant.F2()});
  }
  EXPECT_EQ(d.machine.stiffness(), StiffnessClass::kSoft);
  EXPECT_EQ(episodes, 2);  // the 80 mL and the 20 mL pours; 60 mL is held by F_L
  EXPECT_FALSE(slipping);  // never dropped
  // The soft cup's re-push (10 mm/s × 0.5 into 200 N/m: 1 N/s of grip) closes the 80 mL
  // pour's deficit, 1.41 N / μ − 1.08 N = 0.68 N, in about 0.68 s.
  EXPECT_LT(longest_slip_s, 0.8);
  EXPECT_LT(peak_n, p.over_force_n);  // never crushed
  EXPECT_GE(mu * (plant.F1() + plant.F2()), weight_n);
  std::printf("optical cup: %d slips, longest %.3f s, peak %.3f N, final F1 %.3f N F2 %.3f N\n",
              episodes, longest_slip_s, peak_n, plant.F1(), plant.F2());
}

TEST(GraspSupervisorParams, ErrorsNameTheFieldAndTheRule) {
  GraspSupervisorParams p;
  EXPECT_NO_THROW(ValidateParams(p));
  p.mode = "juggle";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "mode",
                      "mode = \"juggle\": must be one of: grasp, manipulate, explore, optical");
  p = {};
  p.desired_force_n = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "desired_force_n",
                      "desired_force_n = -1: must be finite and > 0 N");
  p = {};
  p.force_tolerance = 1.5;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "force_tolerance",
                      "force_tolerance = 1.5: must be finite and < 1");
  p.force_tolerance = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "force_tolerance",
                      "force_tolerance = 0: must be finite and > 0");
  p = {};
  p.finger2_gain_m_s_per_n = std::nan("");
  EXPECT_CONFIG_ERROR(ValidateParams(p), "finger2_gain_m_s_per_n",
                      "finger2_gain_m_s_per_n = nan: must be finite and > 0 m/s per N");
  p = {};
  p.desired_force_n = 2.0;  // above F_H = 1.8
  EXPECT_CONFIG_ERROR(ValidateParams(p), "over_force_n",
                      "over_force_n = 1.8: must be > desired_force_n unless mode is optical");
  p.mode = "optical";  // the optical mode closes on F_L and F_H alone
  EXPECT_NO_THROW(ValidateParams(p));
  p = {};
  p.over_force_n = 0.4;  // below F_L = 0.5
  EXPECT_CONFIG_ERROR(ValidateParams(p), "over_force_n",
                      "over_force_n = 0.4: must be finite and > touch_force_n (0.5)");
  p = {};
  p.on_contact_lost = "panic";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "on_contact_lost",
                      "on_contact_lost = \"panic\": must be one of: make_contact, release");
  p = {};
  p.phi_threshold_rad = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "phi_threshold_rad",
                      "phi_threshold_rad = 0: must be finite and > 0 rad");
  p = {};
  p.two_finger_force_n = 0.05;  // below the contact threshold
  EXPECT_CONFIG_ERROR(ValidateParams(p), "two_finger_force_n",
                      "two_finger_force_n = 0.05: must be finite and > contact_threshold_n (0.1)");
  p = {};
  p.contact_hysteresis_n = 0.1;  // not below the contact threshold
  EXPECT_CONFIG_ERROR(ValidateParams(p), "contact_hysteresis_n",
                      "contact_hysteresis_n = 0.1: must be finite and < contact_threshold_n");
  p = {};
  p.hold_s = -2;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "hold_s", "hold_s = -2: must be finite and >= 0 s");
  p = {};
  p.soft_repush_scale = 2;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "soft_repush_scale",
                      "soft_repush_scale = 2: must be finite and <= 1");
  EXPECT_CONFIG_ERROR(GraspPhaseMachine m(p), "soft_repush_scale",
                      "soft_repush_scale = 2: must be finite and <= 1");
}

}  // namespace
}  // namespace vtp
