// TactileServo and TwistFusion wired in a graph file behind the simulated tactile chain
// (TactileSim → TaxelCalibration → ContactFeatures), loaded from YAML and run by the
// Executor under `clock: simulated`. Open loop (no plant): the sensor is pressed with
// 1.2 N (ContactFeatures measures about 0.8 N of it
// at 600 frames) against a 0.3 N set point, so the servo must command a retreat (+z in S), which
// the fusion sends to the world through X_WS (here S's z is −z_W: a sensor facing up).

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "pipeline/config_error.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "stages/builtin_catalog.h"
#include "stages/fusion/tactile_servo.h"
#include "stages/fusion/twist_fusion_stage.h"

namespace vtp {
namespace {

constexpr const char* kGraph = R"(name: fusion_chain
clock: simulated
stages:
  array:
    kind: TactileSim
    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 1900, seed: 3,
             peak_force_n: 1.2, motion: press_hold_release, ramp_s: 0.1}
  calib:
    kind: TaxelCalibration
    params: {gain_pa_per_count: 10, tare_frames: 10}
  features:
    kind: ContactFeatures
  servo:
    kind: TactileServo
    params: {set_force_n: 0.3, set_x_m: 0.0375, set_y_m: 0.0375, kp: [1, 1, 0.01, 1],
             ki: [0, 0, 0, 0], sensor_frame: tip}
  fusion:
    kind: TwistFusion
    params: {p_tact_diagonal: [0, 0, 1, 0, 0, 0], p_vis_diagonal: [0, 0, 0, 0, 0, 0],
             sensor_quat_wxyz: [0, 1, 0, 0], sensor_frame: tip}
connections:
  - {from: array.frames, to: calib.raw, capacity: 64, overflow: block}
  - {from: calib.frames, to: features.frames, capacity: 64, overflow: block}
  - {from: features.contacts, to: servo.contacts, capacity: 64, overflow: block}
  - {from: servo.twist, to: fusion.tactile, capacity: 64, overflow: block}
)";

TEST(FusionGraph, TactileChainDrivesServoAndFusion) {
  std::unique_ptr<Graph> graph;
  try {
    graph = Graph::FromText(kGraph, "fusion_chain.yaml", BuiltinCatalog());
  } catch (const ConfigError& e) {
    FAIL() << e.what();
  }
  constexpr std::int64_t kFrames = 600;  // 0.32 s at 1.9 kHz: ramp over, force held
  Executor executor(*graph, RunOptions{0, kFrames, false, 32});
  executor.Start();
  if (!executor.WaitFor(60'000'000'000)) {
    ADD_FAILURE() << "the run did not end";
    executor.RequestStop();
  }
  executor.Join();
  ASSERT_FALSE(executor.failure()) << executor.failure()->message;

  const auto& servo = *static_cast<const TactileServo*>(graph->FindStage("servo"));
  const auto& fusion = *static_cast<const TwistFusion*>(graph->FindStage("fusion"));
  EXPECT_EQ(servo.metrics().bad_inputs.Get(), 0u);
  EXPECT_EQ(fusion.metrics().bad_inputs.Get(), 0u);
  EXPECT_EQ(fusion.metrics().processed.Get(), servo.metrics().processed.Get());
  EXPECT_GE(servo.metrics().processed.Get(), static_cast<std::uint64_t>(kFrames - 10));

  const TactileServoStep& last = servo.law().last();
  ASSERT_TRUE(last.in_contact);
  EXPECT_GT(last.measurement[2], 0.5);
  EXPECT_LT(last.measurement[2], 1.3);
  EXPECT_NEAR(last.error[2], last.measurement[2] - 0.3, 1e-12);
  EXPECT_LT(last.twist[2], 0.0);  // retreat: −z in S (z is the outward normal)
  const Twist& out = fusion.last_twist();
  EXPECT_EQ(out.expressed_in.view(), "world");
  EXPECT_EQ(out.body.view(), "tip");
  EXPECT_NEAR(out.linear_m_s.z(), -last.twist[2], 1e-12);  // S's z is −z_W
  EXPECT_EQ(out.linear_m_s.x(), 0.0);                      // masked by P_tact
  EXPECT_EQ(out.angular_rad_s.norm(), 0.0);
}

}  // namespace
}  // namespace vtp
