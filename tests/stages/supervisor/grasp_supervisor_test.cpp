#include "stages/supervisor/grasp_supervisor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "pipeline/config_error.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

using testing::StageHarness;

constexpr std::int64_t kStepNs = 4'000'000;

ContactSet Contact(std::uint32_t sensor_id, double force_n, double phi_rad = 0) {
  ContactSet s;
  s.sensor_id = sensor_id;
  if (force_n > 0) {
    s.count = 1;
    s.contacts[0].force_n = force_n;
    s.contacts[0].phi_rad = phi_rad;
  }
  return s;
}

struct Rig {
  explicit Rig(const GraspSupervisorStageParams& p) : stage(p), h(stage) {
    h.Watch<FusionState>("state");
    h.Watch<GripperCommand>("gripper");
    h.Watch<PhaseEvent>("phase_events");
  }
  /// One control step: both fingers' contacts at the next 250 Hz tick.
  void Step(double f1, double f2, double phi1 = 0) {
    t_ns += kStepNs;
    h.SetTimeNs(t_ns);
    h.Feed("contacts2", Contact(1, f2), t_ns);
    h.Feed("contacts1", Contact(0, f1, phi1), t_ns);
    h.Process();
    Collect();
  }
  void Collect() {
    for (auto& m : h.Drain<FusionState>("state")) states.push_back(m.payload);
    for (auto& m : h.Drain<GripperCommand>("gripper")) commands.push_back(m.payload);
    for (auto& m : h.Drain<PhaseEvent>("phase_events")) phases.push_back(m.payload);
  }
  GraspSupervisor stage;
  StageHarness h;
  std::int64_t t_ns = 0;
  std::vector<FusionState> states;
  std::vector<GripperCommand> commands;
  std::vector<PhaseEvent> phases;
};

TEST(GraspSupervisorStage, WalksThePhasesFromServoAndContactMessages) {
  GraspSupervisorStageParams p;
  p.hold_s = 0.1;
  Rig r(p);
  ServoStatus moving;
  moving.valid = true;
  moving.error_norm_px = 12;
  r.h.Feed("servo", moving, 0);
  r.Step(0, 0);
  ASSERT_EQ(r.phases.size(), 1u);
  EXPECT_EQ(r.phases[0].from, FusionPhase::kNone);
  EXPECT_EQ(r.phases[0].to, FusionPhase::kApproach);  // vision connected
  EXPECT_EQ(r.states.back().p_vis_diagonal, (std::array<double, 6>{1, 1, 1, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(r.states.back().visual_error_norm, 12);

  ServoEvent converged;
  converged.kind = ServoEvent::Kind::kConverged;
  converged.error_norm_px = 0.4;
  r.h.Feed("servo_events", converged, r.t_ns);
  r.Step(0, 0);
  EXPECT_EQ(r.states.back().phase, FusionPhase::kMakeContact);
  EXPECT_GT(r.commands.back().approach_speed_m_s, 0);
  r.Step(0.3, 0, 0.2);
  EXPECT_EQ(r.states.back().phase, FusionPhase::kReorient);
  EXPECT_LT(r.commands.back().roll_rad_s, 0);
  r.Step(0.3, 0, 0);
  EXPECT_EQ(r.states.back().phase, FusionPhase::kTwoFingerContact);
  r.Step(0.3, 0.3);
  EXPECT_EQ(r.states.back().phase, FusionPhase::kGraspForce);
  EXPECT_NEAR(r.commands.back().v_gripper_m_s, -p.grasp_gain_m_s_per_n * 0.7, 1e-12);
  for (int i = 0; i < 30; ++i) r.Step(1.0, 1.0);
  EXPECT_EQ(r.states.back().phase, FusionPhase::kMaintain);
  for (int i = 0; i < 30; ++i) r.Step(1.0, 1.0);
  EXPECT_EQ(r.states.back().phase, FusionPhase::kRelease);
  r.Step(0, 0);
  EXPECT_EQ(r.states.back().phase, FusionPhase::kDone);

  const std::vector<FusionPhase> expected = {
      FusionPhase::kApproach,         FusionPhase::kMakeContact, FusionPhase::kReorient,
      FusionPhase::kTwoFingerContact, FusionPhase::kGraspForce,  FusionPhase::kMaintain,
      FusionPhase::kRelease,          FusionPhase::kDone};
  ASSERT_EQ(r.phases.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(r.phases[i].to, expected[i]);
  // One state and one command per contacts1 message, each stamped with its phase.
  EXPECT_EQ(r.states.size(), r.commands.size());
  EXPECT_EQ(r.states.size(), 66u);
  EXPECT_EQ(r.commands.back().phase, FusionPhase::kDone);
  EXPECT_EQ(r.stage.metrics().bad_inputs.Get(), 0u);
}

TEST(GraspSupervisorStage, ClosedLoopThroughItsPortsReachesTheDesiredForce) {
  // Two 1-D spring fingertips (500 N/m) against a mounted object, stepped with the
  // stage's own gripper output; the approach direction is +a in this plant.
  GraspSupervisorStageParams p;
  p.desired_force_n = 1.5;
  Rig r(p);
  double s1 = -0.008, s2 = 0.009;
  const double o1 = -0.005, o2 = 0.005, k = 500;
  const auto f1 = [&] { return k * std::max(0.0, s1 - o1); };
  const auto f2 = [&] { return k * std::max(0.0, o2 - s2); };
  for (int i = 0; i < 250 * 8; ++i) {
    r.Step(f1(), f2());
    const GripperCommand& c = r.commands.back();
    const double tool = c.v_tool_m_s + c.approach_speed_m_s;
    s1 += (tool - c.v_gripper_m_s) * kStepNs * 1e-9;
    s2 += (tool + c.v_gripper_m_s) * kStepNs * 1e-9;
  }
  EXPECT_EQ(r.states.back().phase, FusionPhase::kMaintain);
  EXPECT_NEAR(f1(), p.desired_force_n, 0.05 * p.desired_force_n);
  EXPECT_NEAR(f2(), p.desired_force_n, 0.05 * p.desired_force_n);
  EXPECT_EQ(r.phases.size(), 5u);  // make contact … maintain, once each
}

TEST(GraspSupervisorStage, EventsAloneDriveAStepAndMapToFingersBySensorId) {
  GraspSupervisorStageParams p;
  p.finger1_sensor_id = 3;
  p.finger2_sensor_id = 4;
  p.on_contact_lost = "release";
  Rig r(p);
  r.Step(0.3, 0.3);  // no servo: make contact
  r.Step(0.3, 0.3);  // reorient
  r.Step(0.3, 0.3);  // two-finger contact
  r.Step(0.3, 0.3);  // grasp force
  ASSERT_EQ(r.states.back().phase, FusionPhase::kGraspForce);
  EXPECT_EQ(r.phases.front().to, FusionPhase::kMakeContact);

  TactileEvent stranger;
  stranger.sensor_id = 9;
  stranger.kind = TactileEvent::Kind::kContactBroken;
  r.h.Feed("events", stranger, r.t_ns);
  r.h.Process();
  r.Collect();
  EXPECT_EQ(r.stage.metrics().bad_inputs.Get(), 1u);
  EXPECT_EQ(r.states.back().phase, FusionPhase::kGraspForce);

  TactileEvent broken;
  broken.sensor_id = 4;
  broken.kind = TactileEvent::Kind::kContactBroken;
  const std::int64_t event_ns = r.t_ns + 1000;
  r.h.Feed("events", broken, event_ns);
  const std::size_t before = r.states.size();
  r.h.Process();
  r.Collect();
  ASSERT_EQ(r.states.size(), before + 1);  // a step without a contacts1 message
  EXPECT_EQ(r.states.back().phase, FusionPhase::kRelease);
  EXPECT_EQ(r.phases.back().reason.view(), "contact lost: finger 2");
  EXPECT_EQ(r.phases.back().time_ns, event_ns);
}

TEST(GraspSupervisorStage, MalformedContactsAreCountedAndSkipped) {
  Rig r(GraspSupervisorStageParams{});
  ContactSet bad = Contact(0, 1.0);
  bad.contacts[0].force_n = std::nan("");
  r.h.Feed("contacts1", bad, 0);
  r.h.Process();
  r.Collect();
  EXPECT_EQ(r.stage.metrics().bad_inputs.Get(), 1u);
  EXPECT_TRUE(r.states.empty());
  // A malformed finger-2 set is counted; the step still runs on finger 1's.
  ContactSet overfull = Contact(1, 1.0);
  overfull.count = 99;
  r.h.Feed("contacts2", overfull, 0);
  r.h.Feed("contacts1", Contact(0, 0.5), 0);
  r.h.Process();
  r.Collect();
  EXPECT_EQ(r.stage.metrics().bad_inputs.Get(), 2u);
  ASSERT_EQ(r.states.size(), 1u);
  EXPECT_FALSE(r.stage.machine().finger(1).seen);
  EXPECT_DOUBLE_EQ(r.commands.back().finger_force_n[0], 0.5);
}

TEST(GraspSupervisorStage, OpticalModeRepushesOnASlipEvent) {
  GraspSupervisorStageParams p;
  p.mode = "optical";
  Rig r(p);
  for (int i = 0; i < 3; ++i) r.Step(0.6, 0.6);
  ASSERT_EQ(r.states.back().phase, FusionPhase::kMaintain);
  TactileEvent slip;
  slip.sensor_id = 0;
  slip.kind = TactileEvent::Kind::kSlipStarted;
  slip.flags = kFlagTouch | kFlagSlip;
  r.h.Feed("events", slip, r.t_ns);
  r.Step(0.6, 0.5);
  const GripperCommand& c = r.commands.back();
  EXPECT_TRUE(c.flags & kFlagSlip);
  EXPECT_EQ(c.repush_finger, 0);  // finger 1 has the largest element force
  EXPECT_GT(c.repush_m_s.z(), 0);
  TactileEvent over;
  over.sensor_id = 1;
  over.kind = TactileEvent::Kind::kOver;
  r.h.Feed("events", over, r.t_ns);
  r.Step(0.6, 1.85);
  EXPECT_TRUE(r.commands.back().stop);
  EXPECT_EQ(r.commands.back().v_gripper_m_s, 0);
}

}  // namespace
}  // namespace vtp
