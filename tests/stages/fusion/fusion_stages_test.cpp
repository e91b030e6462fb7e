// TactileServo and TwistFusion through the stage harness, the catalog and their
// parameter checks.
#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "pipeline/catalog.h"
#include "pipeline/config_error.h"
#include "stages/fusion/tactile_servo.h"
#include "stages/fusion/twist_fusion_stage.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

using ::testing::HasSubstr;
using vtp::testing::StageHarness;

ContactSet OneContact(double x, double y, double force, double orientation) {
  ContactSet s;
  s.count = 1;
  s.contacts[0].id = 3;
  s.contacts[0].x_m = x;
  s.contacts[0].y_m = y;
  s.contacts[0].force_n = force;
  s.contacts[0].orientation_rad = orientation;
  s.contacts[0].eccentricity = 0.9;
  return s;
}

Twist MakeTwist(std::string_view frame, Eigen::Vector3d v, Eigen::Vector3d w) {
  Twist t;
  t.body.assign("sensor");
  t.base.assign("world");
  t.expressed_in.assign(frame);
  t.linear_m_s = v;
  t.angular_rad_s = w;
  return t;
}

TEST(TactileServoStage, EmitsSensorFrameTwistAndStatus) {
  TactileServoParams p;
  p.kp = {2, 2, 0.01, 1};
  p.ki = {0, 0, 0, 0};
  p.sensor_frame = "left_tip";
  TactileServo stage(p);
  StageHarness h(stage);
  h.Watch<Twist>("twist");
  h.Watch<TactileServoStatus>("status");
  h.Feed("contacts", OneContact(0.001, 0, 1.5, 0), 1'000'000);
  h.ProcessAll();
  const auto twists = h.Drain<Twist>("twist");
  ASSERT_EQ(twists.size(), 1u);
  const Twist& t = twists[0].payload;
  EXPECT_EQ(t.body.view(), "left_tip");
  EXPECT_EQ(t.base.view(), "world");
  EXPECT_EQ(t.expressed_in.view(), "left_tip");
  EXPECT_EQ(twists[0].origin_ns, 1'000'000);
  EXPECT_NEAR(t.linear_m_s.x(), 0.002, 1e-12);   // 2/s · 1 mm
  EXPECT_NEAR(t.linear_m_s.z(), -0.005, 1e-12);  // 0.01 m/(N s) · 0.5 N: retract (−z)
  EXPECT_NEAR(t.angular_rad_s.y(), 0.1, 1e-12);  // 50 rad/m · 2/s · 1 mm
  const auto status = h.Drain<TactileServoStatus>("status");
  ASSERT_EQ(status.size(), 1u);
  EXPECT_TRUE(status[0].payload.in_contact);
  EXPECT_EQ(status[0].payload.contact_id, 3);
  EXPECT_NEAR(status[0].payload.error[2], 0.5, 1e-12);
}

TEST(TactileServoStage, CountsStaleAndNonFiniteInput) {
  TactileServo stage(TactileServoParams{});
  StageHarness h(stage);
  h.Watch<Twist>("twist");
  h.Watch<TactileServoStatus>("status");
  h.Feed("contacts", OneContact(0, 0, 1, 0), 8'000'000);
  h.Feed("contacts", OneContact(0, 0, 1, 0), 4'000'000);  // older than the previous one
  h.Feed("contacts", OneContact(NAN, 0, 1, 0), 12'000'000);
  h.Feed("contacts", OneContact(0, 0, 1, 0), 16'000'000);
  h.ProcessAll();
  EXPECT_EQ(h.Drain<Twist>("twist").size(), 2u);
  EXPECT_EQ(stage.metrics().bad_inputs.Get(), 2u);
}

TEST(TwistFusionStage, TactileOnlyIsRotatedToWorld) {
  TwistFusionParams p;
  p.p_tact_diagonal = {1, 1, 1, 1, 1, 1};
  p.sensor_xyz_m = {0.5, 0, 0.2};
  p.sensor_quat_wxyz = {std::cos(std::numbers::pi / 4), 0, 0, std::sin(std::numbers::pi / 4)};
  TwistFusion stage(p);
  StageHarness h(stage);
  h.Watch<Twist>("twist");
  h.Watch<FusionState>("state");
  h.Feed("tactile", MakeTwist("sensor", {0.01, 0, 0}, {0, 0, 0.2}), 7);
  h.ProcessAll();
  const auto out = h.Drain<Twist>("twist");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].payload.expressed_in.view(), "world");
  EXPECT_EQ(out[0].payload.base.view(), "world");
  EXPECT_EQ(out[0].payload.body.view(), "sensor");
  EXPECT_EQ(out[0].origin_ns, 7);
  EXPECT_TRUE(out[0].payload.linear_m_s.isApprox(Eigen::Vector3d(0, 0.01, 0), 1e-12));
  EXPECT_TRUE(out[0].payload.angular_rad_s.isApprox(Eigen::Vector3d(0, 0, 0.2), 1e-12));
  const auto st = h.Drain<FusionState>("state");
  ASSERT_EQ(st.size(), 1u);
  EXPECT_TRUE(st[0].payload.tactile_priority);
  EXPECT_EQ(st[0].payload.p_tact_diagonal[0], 1.0);
}

TEST(TwistFusionStage, SpatialModeAppliesTheAdjoint) {
  TwistFusionParams p;
  p.p_tact_diagonal = {1, 1, 1, 1, 1, 1};
  p.sensor_xyz_m = {1, 0, 0};
  p.sensor_quat_wxyz = {std::cos(std::numbers::pi / 4), 0, 0, std::sin(std::numbers::pi / 4)};
  p.world_twist = "spatial";
  TwistFusion stage(p);
  StageHarness h(stage);
  h.Watch<Twist>("twist");
  h.Feed("tactile", MakeTwist("sensor", {1, 0, 0}, {0, 0, 1}));
  h.ProcessAll();
  const auto out = h.Drain<Twist>("twist");
  ASSERT_EQ(out.size(), 1u);
  // Hand-computed in twist_fusion_test: the body point at W's origin stands still.
  EXPECT_LT(out[0].payload.linear_m_s.norm(), 1e-12);
  EXPECT_NEAR(out[0].payload.angular_rad_s.z(), 1, 1e-12);
}

TEST(TwistFusionStage, BlendsVisualFromWorldFrameWithProjectors) {
  TwistFusionParams p;  // maintain phase: P_tact = (0,0,1,1,1,0), P_vis = (1,1,0,0,0,0)
  p.sensor_quat_wxyz = {0, 1, 0, 0};  // S flipped about x: y_S = −y_W, z_S = −z_W
  TwistFusion stage(p);
  StageHarness h(stage);
  h.Watch<Twist>("twist");
  // The visual servo commands +y_W and +z_W (world frame); tactile commands z_S and ωx_S.
  h.Feed("visual", MakeTwist("world", {0, 0.02, 0.03}, {0, 0, 0}));
  h.Feed("tactile", MakeTwist("sensor", {0.5, 0.5, 0.004}, {0.1, 0, 0.7}));
  h.ProcessAll();
  const auto out = h.Drain<Twist>("twist");
  ASSERT_EQ(out.size(), 1u);
  // In S the visual twist is (0, −0.02, −0.03): P_vis keeps vy_S = −0.02; P_tact keeps
  // vz_S = 0.004 and ωx_S = 0.1. Back in W: vy_W = 0.02, vz_W = −0.004, ωx_W = 0.1.
  EXPECT_TRUE(out[0].payload.linear_m_s.isApprox(Eigen::Vector3d(0, 0.02, -0.004), 1e-12))
      << out[0].payload.linear_m_s.transpose();
  EXPECT_TRUE(out[0].payload.angular_rad_s.isApprox(Eigen::Vector3d(0.1, 0, 0), 1e-12));
}

TEST(TwistFusionStage, StateInputSetsProjectorsAndPriority) {
  TwistFusionParams p;
  TwistFusion stage(p);
  StageHarness h(stage);
  h.Watch<Twist>("twist");
  h.Watch<FusionState>("state");
  FusionState s;
  s.phase = FusionPhase::kApproach;
  s.p_tact_diagonal = {1, 0, 0, 0, 0, 0};
  s.p_vis_diagonal = {1, 1, 1, 1, 1, 1};
  s.tactile_priority = false;  // visual wins on vx
  h.Feed("state", s);
  h.Feed("visual", MakeTwist("sensor", {0.1, 0.2, 0.3}, {0, 0, 0}));
  h.Feed("tactile", MakeTwist("sensor", {5, 5, 5}, {5, 5, 5}));
  h.ProcessAll();
  const auto out = h.Drain<Twist>("twist");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].payload.linear_m_s.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3), 1e-12));
  EXPECT_TRUE(out[0].payload.angular_rad_s.isZero());
  const auto st = h.Drain<FusionState>("state");
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0].payload.phase, FusionPhase::kApproach);
  EXPECT_FALSE(st[0].payload.tactile_priority);

  // A state with a non-0/1 projector is bad input: the defaults apply.
  s.p_tact_diagonal[2] = 0.5;
  h.Feed("state", s);
  h.Feed("tactile", MakeTwist("sensor", {0, 0, 0.004}, {0, 0, 0}));
  h.ProcessAll();
  const auto out2 = h.Drain<Twist>("twist");
  ASSERT_EQ(out2.size(), 1u);
  EXPECT_EQ(stage.metrics().bad_inputs.Get(), 1u);
  EXPECT_NEAR(out2[0].payload.linear_m_s.z(), 0.004 + 0.3 * 0, 1e-12);  // P_vis(vz) = 0
  EXPECT_NEAR(out2[0].payload.linear_m_s.x(), 0.1, 1e-12);              // P_vis(vx) = 1
}

TEST(TwistFusionStage, StaleVisualCountsAsZeroAndPoseInputWins) {
  TwistFusionParams p;
  p.visual_timeout_s = 0.05;
  TwistFusion stage(p);
  StageHarness h(stage);
  h.Watch<Twist>("twist");
  SensorPose X_WS;
  X_WS.X_WS.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()));
  h.Feed("pose", X_WS);
  h.SetTimeNs(0);
  h.Feed("visual", MakeTwist("sensor", {0.01, 0, 0}, {0, 0, 0}));
  h.SetTimeNs(40'000'000);
  h.Feed("tactile", MakeTwist("sensor", {0, 0, 0}, {0, 0, 0}));
  h.ProcessAll();
  h.SetTimeNs(60'000'000);
  h.Feed("tactile", MakeTwist("sensor", {0, 0, 0}, {0, 0, 0}));
  h.ProcessAll();
  const auto out = h.Drain<Twist>("twist");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].payload.linear_m_s.x(), -0.01, 1e-12);  // R_WS = Rz(π) from the pose
  EXPECT_TRUE(out[1].payload.linear_m_s.isZero());           // 60 ms old: stale
  EXPECT_EQ(stage.stale_visual(), 1u);
}

TEST(TwistFusionStage, TactileInWrongFrameIsBadInput) {
  TwistFusion stage(TwistFusionParams{});
  StageHarness h(stage);
  h.Watch<Twist>("twist");
  h.Feed("tactile", MakeTwist("camera", {0, 0, 0.01}, {0, 0, 0}));
  h.Feed("visual", MakeTwist("camera", {0.01, 0, 0}, {0, 0, 0}));
  h.Feed("tactile", MakeTwist("sensor", {0, 0, 0.01}, {0, 0, 0}));
  h.ProcessAll();
  const auto out = h.Drain<Twist>("twist");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].payload.linear_m_s.isApprox(Eigen::Vector3d(0, 0, 0.01)));  // no visual
  EXPECT_EQ(stage.metrics().bad_inputs.Get(), 2u);
}

TEST(FusionParams, ErrorsNameTheFieldAndTheRule) {
  TactileServoParams t;
  t.kp = {1, 1, 1};
  EXPECT_CONFIG_ERROR(TactileServo stage(t), "kp",
                      "kp = [1, 1, 1]: must be a list of 4 finite numbers, each >= 0");
  t = {};
  t.ki = {1, -1, 0, 0};
  EXPECT_CONFIG_ERROR(TactileServo stage(t), "ki",
                      "ki = [1, -1, 0, 0]: must be a list of 4 finite numbers, each >= 0");
  t = {};
  t.projector_diagonal = {1, 1, 1, 0.5, 0, 0};
  EXPECT_CONFIG_ERROR(TactileServo stage(t), "projector_diagonal",
                      "projector_diagonal = [1, 1, 1, 0.5, 0, 0]: must be a list of 6 entries, "
                      "each 0 or 1");
  t = {};
  t.jacobian_scale = {1, 1, 1, NAN, 1, 1};
  EXPECT_CONFIG_ERROR(TactileServo stage(t), "jacobian_scale",
                      "must be a list of 6 finite numbers");
  t = {};
  t.min_force_n = 0;
  EXPECT_CONFIG_ERROR(TactileServo stage(t), "min_force_n",
                      "min_force_n = 0: must be finite and > 0 N");
  t = {};
  t.min_eccentricity = 1.5;
  EXPECT_CONFIG_ERROR(TactileServo stage(t), "min_eccentricity",
                      "min_eccentricity = 1.5: must be in [0, 1]");
  t = {};
  t.set_x_m = INFINITY;
  EXPECT_CONFIG_ERROR(TactileServo stage(t), "set_x_m", "set_x_m = inf: must be finite");
  t = {};
  t.sensor_frame = std::string(40, 's');
  EXPECT_CONFIG_ERROR(TactileServo stage(t), "sensor_frame", "must be 1 to 31 characters");
  t = {};
  t.base_frame = "";
  EXPECT_CONFIG_ERROR(TactileServo stage(t), "base_frame",
                      "base_frame = \"\": must be 1 to 31 characters");
  EXPECT_NO_THROW(TactileServo stage(TactileServoParams{}));

  TwistFusionParams f;
  f.priority = "vision";
  EXPECT_CONFIG_ERROR(TwistFusion stage(f), "priority",
                      "priority = \"vision\": must be one of: tactile, visual, none");
  f = {};
  f.p_vis_diagonal = {1, 1, 0, 0, 0};
  EXPECT_CONFIG_ERROR(TwistFusion stage(f), "p_vis_diagonal",
                      "p_vis_diagonal = [1, 1, 0, 0, 0]: must be a list of 6 entries, each 0 or 1");
  f = {};
  f.sensor_xyz_m = {0, 0};
  EXPECT_CONFIG_ERROR(TwistFusion stage(f), "sensor_xyz_m",
                      "sensor_xyz_m = [0, 0]: must be a list of 3 finite numbers");
  f = {};
  f.sensor_quat_wxyz = {1, 1, 0, 0};
  EXPECT_CONFIG_ERROR(TwistFusion stage(f), "sensor_quat_wxyz",
                      "sensor_quat_wxyz = [1, 1, 0, 0]: must be a unit quaternion");
  f = {};
  f.world_twist = "body";
  EXPECT_CONFIG_ERROR(TwistFusion stage(f), "world_twist",
                      "world_twist = \"body\": must be one of: sensor_origin, spatial");
  f = {};
  f.trigger = "none";
  EXPECT_CONFIG_ERROR(TwistFusion stage(f), "trigger",
                      "trigger = \"none\": must be one of: tactile, visual");
  f = {};
  f.visual_timeout_s = -1;
  EXPECT_CONFIG_ERROR(TwistFusion stage(f), "visual_timeout_s",
                      "visual_timeout_s = -1: must be finite and >= 0 s");
  f = {};
  f.world_frame = "sensor";
  EXPECT_CONFIG_ERROR(TwistFusion stage(f), "sensor_frame",
                      "sensor_frame = \"sensor\": must be different from world_frame");
  EXPECT_NO_THROW(TwistFusion stage(TwistFusionParams{}));
}

TEST(FusionCatalog, KindsListPortsAndBuildFromYaml) {
  Catalog c;
  c.Add<TactileServo>();
  c.Add<TwistFusion>();
  const KindInfo* servo = c.Find("TactileServo");
  const KindInfo* fusion = c.Find("TwistFusion");
  ASSERT_NE(servo, nullptr);
  ASSERT_NE(fusion, nullptr);
  EXPECT_EQ(fusion->ports.size(), 6u);
  EXPECT_EQ(servo->ports.size(), 3u);
  std::vector<ParamProblem> problems;
  for (const KindInfo* kind : {servo, fusion}) {
    EXPECT_NE(kind->make(YAML::Node(YAML::NodeType::Map), problems), nullptr) << kind->kind;
  }
  EXPECT_TRUE(problems.empty());
  auto ok = servo->make(YAML::Load("{kp: [1, 1, 0.01, 1], set_force_n: 2}"), problems);
  EXPECT_NE(ok, nullptr);
  EXPECT_TRUE(problems.empty());
  auto bad = fusion->make(YAML::Load("{p_tact_diagonal: [1, 2, 0, 0, 0, 0]}"), problems);
  EXPECT_EQ(bad, nullptr);
  ASSERT_FALSE(problems.empty());
  EXPECT_THAT(problems[0].message, HasSubstr("p_tact_diagonal"));
}

}  // namespace
}  // namespace vtp
