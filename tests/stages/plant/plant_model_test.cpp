// PlantModel, the pure plant: kinematics, analytic contact, friction, lift and the F/T
// reading, against closed-form expectations.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/plant/plant_model.h"
#include "tests/testing/expect_config_error.h"

namespace vtp {
namespace {

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

PlantParams Defaults() {
  PlantParams p;
  p.ideal = true;
  return p;
}

/// Closes the gripper at `rate` until each finger presses with about `force_n`.
void CloseTo(PlantModel& m, double force_n, double rate_m_s = -0.01) {
  for (int i = 0; i < 10000 && m.truth().contacts[0].normal_force_n < force_n; ++i) {
    m.Step(kZero, kZero, rate_m_s);
  }
}

TEST(PlantModel, ConstantTwistMovesTheToolByVelocityTimesTime) {
  PlantModel m(Defaults());
  const Eigen::Vector3d start = m.X_WT().translation();
  const Eigen::Vector3d v(0.01, 0, 0.005);
  for (int i = 0; i < 250; ++i) m.Step(v, kZero, 0);
  EXPECT_NEAR(m.truth().time_s, 1.0, 1e-12);
  EXPECT_LT((m.X_WT().translation() - (start + v * 1.0)).norm(), 1e-12);
  EXPECT_FALSE(m.truth().contacts[0].in_contact);
  EXPECT_EQ(m.truth().object_state, PlantObjectState::kOnMount);

  PlantModel turn(Defaults());
  for (int i = 0; i < 250; ++i) turn.Step(kZero, Eigen::Vector3d(0, 0, 0.5), 0);
  const Eigen::AngleAxisd aa(turn.X_WT().linear());
  EXPECT_NEAR(aa.angle(), 0.5, 1e-12);
  EXPECT_NEAR(aa.axis().z(), 1.0, 1e-12);
  EXPECT_LT((turn.X_WT().translation() - start).norm(), 1e-15);
}

TEST(PlantModel, SensorFramesFaceEachOtherAcrossTheOpening) {
  PlantModel m(Defaults());
  const Eigen::Isometry3d left = m.X_WS(PlantModel::kLeft), right = m.X_WS(PlantModel::kRight);
  EXPECT_LT((left.translation() - Eigen::Vector3d(0, 0.03, 0.05)).norm(), 1e-15);
  EXPECT_LT((right.translation() - Eigen::Vector3d(0, -0.03, 0.05)).norm(), 1e-15);
  EXPECT_LT((left.linear().col(2) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-15);
  EXPECT_LT((right.linear().col(2) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
  EXPECT_NEAR(left.linear().determinant(), 1, 1e-15);
  EXPECT_NEAR(right.linear().determinant(), 1, 1e-15);
}

TEST(PlantModel, ClosingOnTheCylinderTouchesAtTheRightTimeWithForceStiffnessTimesPenetration) {
  PlantParams p = Defaults();  // opening 60 mm, cylinder Ø 40 mm: touch after 2 s at 10 mm/s
  PlantModel m(p);
  int first_contact_step = -1;
  for (int i = 1; i <= 600; ++i) {
    m.Step(kZero, kZero, -0.01);
    if (first_contact_step < 0 && m.truth().contacts[0].in_contact) first_contact_step = i;
  }
  EXPECT_NEAR(first_contact_step, 500, 1);  // 2 s × 250 Hz
  const double penetration_m = 0.5 * (2 * p.object_radius_m - m.truth().opening_m);
  EXPECT_NEAR(penetration_m, 0.002, 1e-12);
  for (const PlantContactTruth& c : m.truth().contacts) {
    ASSERT_TRUE(c.in_contact);
    EXPECT_NEAR(c.penetration_m, penetration_m, 1e-12);
    EXPECT_NEAR(c.normal_force_n, p.contact_stiffness_n_m * penetration_m, 1e-9);
    // The line runs along the rows, centred on the array (the object is longer than it).
    EXPECT_NEAR(c.x_m, 0.5 * (p.cols - 1) * p.pitch_m, 1e-12);
    EXPECT_NEAR(c.y_m, 0.5 * (p.rows - 1) * p.pitch_m, 1e-12);
    EXPECT_NEAR(c.orientation_rad, M_PI / 2, 1e-12);
    EXPECT_NEAR(c.line_length_m, p.rows * p.pitch_m, 1e-12);
    EXPECT_NEAR(c.position_W.z(), 0.05, 1e-12);
    EXPECT_NEAR(std::abs(c.position_W.y()), 0.5 * m.truth().opening_m, 1e-12);
  }
  // Symmetric grasp: the forces cancel on the mount.
  EXPECT_LT(m.truth().ft_force_n.norm(), 1e-9);
  EXPECT_LT(m.truth().ft_torque_n_m.norm(), 1e-9);
}

TEST(PlantModel, ForceTorqueSensorReadsTheReactionOfTheFingerForces) {
  PlantParams p = Defaults();
  p.tool_y_m = 0.005;  // off-centre: the right finger arrives first and pushes alone
  PlantModel m(p);
  while (m.truth().opening_m > 0.04 + 1e-12) m.Step(kZero, kZero, -0.01);
  const PlantTruth& t = m.truth();
  ASSERT_TRUE(t.contacts[1].in_contact);
  EXPECT_FALSE(t.contacts[0].in_contact);
  EXPECT_NEAR(t.contacts[1].penetration_m, 0.005, 1e-9);  // right pad at y = −15 mm
  EXPECT_NEAR(t.ft_force_n.y(), 5.0, 1e-6);
  EXPECT_NEAR(t.ft_torque_n_m.x(), -0.05 * 5.0, 1e-6);  // r = (0, −0.015, 0.05)
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  for (const PlantContactTruth& c : t.contacts) {
    if (!c.in_contact) continue;
    force += c.force_W;
    torque += c.position_W.cross(c.force_W);  // mount origin M at the world origin
  }
  EXPECT_LT((t.ft_force_n - force).norm(), 1e-12);
  EXPECT_LT((t.ft_torque_n_m - torque).norm(), 1e-12);
}

TEST(PlantModel, FrictionSticksInsideTheConeAndSlipsOnIt) {
  PlantModel m(Defaults());
  CloseTo(m, 2.0);
  const double normal_n = m.truth().contacts[0].normal_force_n;
  // 0.5 mm along x: each sticking contact stretches 0.5 mm at 1000 N/m.
  for (int i = 0; i < 25; ++i) m.Step(Eigen::Vector3d(0.005, 0, 0), kZero, 0);
  EXPECT_NEAR(m.truth().ft_force_n.x(), 2 * 1000 * 0.0005, 1e-9);
  EXPECT_FALSE(m.truth().contacts[0].slipping);
  // 5 mm more: both on the cone, μ·F_n each.
  for (int i = 0; i < 250; ++i) m.Step(Eigen::Vector3d(0.005, 0, 0), kZero, 0);
  EXPECT_TRUE(m.truth().contacts[0].slipping);
  EXPECT_TRUE(m.truth().contacts[1].slipping);
  EXPECT_NEAR(m.truth().ft_force_n.x(), 2 * 0.5 * normal_n, 1e-9);
  EXPECT_EQ(m.truth().object_state, PlantObjectState::kOnMount);
}

TEST(PlantModel, LiftsWhenTheGraspCarriesTheWeightAndDropsWhenItCannot) {
  PlantParams p = Defaults();
  PlantModel m(p);
  const double weight_n = m.mass_kg() * p.gravity_m_s2;
  EXPECT_NEAR(m.mass_kg(), 700 * M_PI * 0.02 * 0.02 * 0.1, 1e-12);
  CloseTo(m, 2.0);
  for (int i = 0; i < 250; ++i) m.Step(Eigen::Vector3d(0, 0, 0.01), kZero, 0);
  const PlantTruth& held = m.truth();
  EXPECT_EQ(held.object_state, PlantObjectState::kHeld);
  EXPECT_NEAR(held.X_WO.translation_m.z(), 0.05 + 0.01,
              2 * 0.01 / 250);  // follows from the 2nd step
  // Off the mount, the tared F/T reads minus the object's weight.
  EXPECT_NEAR(held.ft_force_n.z(), weight_n, 1e-12);
  EXPECT_NEAR(held.ft_torque_n_m.norm(), 0, 1e-12);
  // The fingers carry the weight between them.
  EXPECT_NEAR(held.contacts[0].force_W.z() + held.contacts[1].force_W.z(), weight_n, 1e-9);
  // Open slowly: once μ·ΣF < m·g the object slides down and lands on the mount.
  bool slid = false;
  for (int i = 0; i < 2000 && m.truth().object_state != PlantObjectState::kOnMount; ++i) {
    m.Step(kZero, kZero, 0.002);
    slid = slid || m.truth().object_state == PlantObjectState::kSliding;
  }
  EXPECT_TRUE(slid);
  EXPECT_EQ(m.truth().object_state, PlantObjectState::kOnMount);
  EXPECT_NEAR(m.truth().X_WO.translation_m.z(), 0.05, 1e-12);
}

TEST(PlantModel, TooWeakAGraspSlidesOverTheObjectInsteadOfLifting) {
  PlantParams p = Defaults();
  p.added_mass_kg = 1.0;  // ≈ 10.7 N against μ·ΣF = 2 N
  PlantModel m(p);
  CloseTo(m, 2.0);
  for (int i = 0; i < 250; ++i) m.Step(Eigen::Vector3d(0, 0, 0.01), kZero, 0);
  EXPECT_EQ(m.truth().object_state, PlantObjectState::kOnMount);
  EXPECT_TRUE(m.truth().contacts[0].slipping);
  // The cone's pull is what the mount feels.
  EXPECT_NEAR(m.truth().ft_force_n.z(), 2 * 0.5 * m.truth().contacts[0].normal_force_n, 1e-9);
}

TEST(PlantModel, TubeHasTheCylindersGeometryAndAShellsMass) {
  PlantParams p = Defaults();
  p.object = "tube";
  p.object_radius_m = 0.005;  // the 10 mm tube
  p.tube_wall_m = 0.001;
  p.opening_m = 0.012;
  PlantModel m(p);
  EXPECT_NEAR(m.mass_kg(), 700 * M_PI * (0.005 * 0.005 - 0.004 * 0.004) * 0.1, 1e-15);
  for (int i = 0; i < 100; ++i) m.Step(kZero, kZero, -0.01);  // 4 mm closed
  EXPECT_NEAR(m.truth().contacts[0].penetration_m, 0.5 * (0.010 - m.truth().opening_m), 1e-12);
}

TEST(PlantModel, TurningTheToolTurnsTheContactLineOnThePad) {
  PlantModel m(Defaults());
  CloseTo(m, 1.0);
  // 0.3 rad about the closing axis y_T (= y of W here): the object's axis turns on the pads.
  for (int i = 0; i < 30; ++i) m.Step(kZero, Eigen::Vector3d(0, 2.5, 0), 0);
  const double left = m.truth().contacts[0].orientation_rad;
  EXPECT_NEAR(std::abs(left), M_PI / 2 - 0.3, 1e-9);
}

// A flat pad pitched against the cylinder's axis is pressed deeper at one end: a wedge.
// The part of the pad's line with positive depth is the contact, its mean depth the
// penetration (so tan(theta) x length / 2 once the shallow end has lifted off), the
// centre moves towards the deep end, and the contact point lies on the pad where the pad
// is penetration x cos(theta) inside the surface. (Before, a pitched pad kept the full
// line at the centre's depth, and a pitch went unseen by the tactile image.)
TEST(PlantModel, APitchedFlatPadTouchesTheCylinderInAWedgeAtItsDeepEnd) {
  for (const double sign : {1.0, -1.0}) {
    PlantParams p = Defaults();
    PlantModel m(p);
    CloseTo(m, 1.0);
    const double centre_y_m = m.truth().contacts[0].y_m;
    // 0.05 rad about x of W (the tool's centre is on the axis): the pads' lines pitch.
    for (int i = 0; i < 25; ++i) m.Step(kZero, Eigen::Vector3d(sign * 0.5, 0, 0), 0);
    const double theta = 0.05;
    const double pad_length_m = p.rows * p.pitch_m;
    const Eigen::Isometry3d X_WO = m.truth().X_WO.ToIsometry();
    for (const PlantContactTruth& c : m.truth().contacts) {
      ASSERT_TRUE(c.in_contact);
      EXPECT_LT(c.line_length_m, 0.9 * pad_length_m);  // the shallow end lifted
      EXPECT_GT(c.line_length_m, 0.5 * pad_length_m);
      EXPECT_NEAR(c.penetration_m, std::tan(theta) * c.line_length_m / 2, 1e-9);
      EXPECT_NEAR(c.normal_force_n, p.contact_stiffness_n_m * c.penetration_m, 1e-9);
      // The centre is the wedge's midpoint: half its length from the pad's deep end.
      EXPECT_NEAR(std::abs(c.y_m - centre_y_m), 0.5 * (pad_length_m - c.line_length_m), 1e-6);
      const Eigen::Vector3d p_O = X_WO.inverse() * c.position_W;
      EXPECT_NEAR(std::hypot(p_O.x(), p_O.y()),
                  p.object_radius_m - c.penetration_m * std::cos(theta), 1e-9);
    }
  }
}

TEST(PlantModel, CylindricalFingertipPlacesTheContactAtArcLengthRhoAlpha) {
  PlantParams p = Defaults();
  p.fingertip = "cylinder";  // the grasping paper's 8 × 8 array at 2 mm pitch
  p.rows = 8;
  p.cols = 8;
  p.pitch_m = 0.002;
  p.fingertip_radius_m = 0.01;
  p.tool_x_m = 0.002;  // the object axis sits 2 mm behind the fingertips' crest
  p.opening_m = 0.036;
  PlantModel m(p);
  const PlantContactTruth& c = m.truth().contacts[0];
  ASSERT_TRUE(c.in_contact);
  const double u = -0.002, w = 0.018 + 0.01;
  EXPECT_NEAR(c.penetration_m, 0.02 + 0.01 - std::hypot(u, w), 1e-12);
  EXPECT_NEAR(c.x_m, 0.5 * (p.cols - 1) * p.pitch_m + 0.01 * std::atan2(u, w), 1e-12);
  EXPECT_NEAR(c.normal_W.x(), std::sin(std::atan2(u, w)), 1e-12);
}

TEST(PlantModel, CupWallGivesInSeriesWithThePadAndCrushesBeyondItsLimit) {
  PlantParams p = Defaults();
  p.object = "cup";
  p.object_radius_m = 0.035;
  p.opening_m = 0.074;
  p.cup_wall_stiffness_n_m = 250;  // in series with 1000 N/m: 200 N/m
  p.cup_crush_deflection_m = 0.006;
  PlantModel m(p);
  EXPECT_NEAR(m.mass_kg(), 0.004, 1e-15);
  for (int i = 0; i < 200; ++i) m.Step(kZero, kZero, -0.01);  // 8 mm closed: 2 mm each
  const PlantContactTruth& c = m.truth().contacts[0];
  EXPECT_NEAR(c.penetration_m, 0.002, 1e-12);
  EXPECT_NEAR(c.normal_force_n, 200 * 0.002, 1e-9);
  EXPECT_NEAR(c.wall_deflection_m, 0.4 / 250, 1e-12);
  EXPECT_FALSE(m.truth().crushed);
  // 1.5 N would bend the wall 6 mm: squeeze past it, then release; crushed stays latched.
  for (int i = 0; i < 400; ++i) m.Step(kZero, kZero, -0.01);
  EXPECT_TRUE(m.truth().crushed);
  for (int i = 0; i < 700; ++i) m.Step(kZero, kZero, 0.02);
  EXPECT_FALSE(m.truth().contacts[0].in_contact);
  EXPECT_TRUE(m.truth().crushed);
}

TEST(PlantModel, PouringWaterIntoAHeldCupMakesItSlipWhenTheConeIsExceeded) {
  PlantParams p = Defaults();
  p.object = "cup";
  p.object_radius_m = 0.035;
  p.opening_m = 0.074;
  p.added_mass_schedule = {2.0, 0.060, 2.5, 0.080};  // 60 mL at 2 s, 80 mL more at 2.5 s
  PlantModel m(p);
  // 12.8 mm closed: 4.4 mm penetration at 231 N/m (pad and wall), ≈ 1.0 N each.
  for (int i = 0; i < 320; ++i) m.Step(kZero, kZero, -0.01);
  while (m.truth().time_s < 1.9) m.Step(Eigen::Vector3d(0, 0, 0.01), kZero, 0);
  ASSERT_EQ(m.truth().object_state, PlantObjectState::kHeld);
  const double capacity_n =
      0.5 * (m.truth().contacts[0].normal_force_n + m.truth().contacts[1].normal_force_n);
  // 64 g need 0.63 N ≤ capacity; 144 g need 1.41 N > capacity.
  EXPECT_GT(capacity_n, 0.064 * 9.81);
  EXPECT_LT(capacity_n, 0.144 * 9.81);
  while (m.truth().time_s < 2.2) m.Step(kZero, kZero, 0);
  EXPECT_NEAR(m.mass_kg(), 0.064, 1e-15);
  EXPECT_EQ(m.truth().object_state, PlantObjectState::kHeld);
  while (m.truth().time_s < 2.52) m.Step(kZero, kZero, 0);
  EXPECT_NEAR(m.truth().object_mass_kg, 0.144, 1e-15);
  EXPECT_EQ(m.truth().object_state, PlantObjectState::kSliding);
  EXPECT_TRUE(m.truth().contacts[0].slipping);
  EXPECT_FALSE(m.truth().crushed);
}

TEST(PlantModel, BadParametersNameTheFieldAndRule) {
  PlantParams p = Defaults();
  p.object = "teapot";
  EXPECT_CONFIG_ERROR(PlantModel{p}, "object", "must be one of: cylinder, tube, cup, prism");
  p = Defaults();
  p.opening_m = 0.2;
  EXPECT_CONFIG_ERROR(PlantModel{p}, "opening_m", "must be finite and <= max_opening_m (0.1)");
  p = Defaults();
  p.contact_stiffness_n_m = -1;
  EXPECT_CONFIG_ERROR(PlantModel{p}, "contact_stiffness_n_m", "must be finite and > 0 N/m");
  p = Defaults();
  p.added_mass_schedule = {1.0};
  EXPECT_CONFIG_ERROR(PlantModel{p}, "added_mass_schedule", "an even count of numbers");
  p.added_mass_schedule = {2.0, 0.1, 1.0, 0.1};
  EXPECT_CONFIG_ERROR(PlantModel{p}, "added_mass_schedule", ">= 0 and non-decreasing");
  p.added_mass_schedule = {1.0, -0.1};
  EXPECT_CONFIG_ERROR(PlantModel{p}, "added_mass_schedule", "masses are finite and >= 0");
  p.added_mass_schedule = {1.0, 0.1, 1.0, 0.1};  // equal times are fine
  EXPECT_NO_THROW(PlantModel{p});
  p = Defaults();
  p.fingertip = "cylinder";
  p.fingertip_radius_m = 0.005;  // 16 × 5 mm do not fit round 31 mm
  EXPECT_CONFIG_ERROR(PlantModel{p}, "fingertip_radius_m",
                      "to fit on the circumference 2π·radius with fingertip: cylinder");
  p.fingertip_radius_m = 0.0128;  // 80 mm fit round 80.4 mm
  EXPECT_NO_THROW(PlantModel{p});
  p.fingertip_radius_m = 0;  // wraps them exactly once
  EXPECT_NO_THROW(PlantModel{p});
  p = Defaults();
  p.fingertip_radius_m = 0.005;  // a flat pad ignores the radius
  EXPECT_NO_THROW(PlantModel{p});
  p.fingertip_radius_m = 1;
  EXPECT_CONFIG_ERROR(PlantModel{p}, "fingertip_radius_m", "must be finite and < 1 m");
  p = Defaults();
  p.object_radius_m = 0.0005;  // a thin rod: tube_wall_m does not apply to a cylinder
  EXPECT_NO_THROW(PlantModel{p});
  p.object = "tube";
  EXPECT_CONFIG_ERROR(PlantModel{p}, "tube_wall_m", "at most object_radius_m with object: tube");
  p = Defaults();
  p.prism_face_stiffness_pa_m = 0;  // only a prism's faces use it
  EXPECT_NO_THROW(PlantModel{p});
  p.object = "prism";
  EXPECT_CONFIG_ERROR(PlantModel{p}, "prism_face_stiffness_pa_m",
                      "must be finite and > 0 Pa/m with object: prism");
  p = Defaults();
  p.rows = 64;
  p.cols = 17;
  EXPECT_CONFIG_ERROR(PlantModel{p}, "rows", "rows × cols <= 1024");
  p.rows = 16;
  p.cols = 0;
  EXPECT_CONFIG_ERROR(PlantModel{p}, "rows", "such that rows, cols >= 1");
  p = Defaults();
  p.pitch_m = 0.07;  // 16 × 70 mm > 1 m
  EXPECT_CONFIG_ERROR(PlantModel{p}, "pitch_m", "under 1 m a side");
  p = Defaults();
  p.tool_x_m = std::nan("");
  EXPECT_CONFIG_ERROR(PlantModel{p}, "tool_x_m", "must be finite");
  p = Defaults();
  p.gravity_m_s2 = std::numeric_limits<double>::infinity();  // now rejected: not finite
  EXPECT_CONFIG_ERROR(PlantModel{p}, "gravity_m_s2", "gravity_m_s2 = inf: must be finite and >= 0");
}

}  // namespace
}  // namespace vtp
