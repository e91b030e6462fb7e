#include "stages/fusion/tactile_servo_law.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace vtp {
namespace {

ContactSet OneContact(double x, double y, double force, double orientation, double ecc = 0.8,
                      int id = 1) {
  ContactSet s;
  s.count = 1;
  ContactSet::Contact& c = s.contacts[0];
  c.id = id;
  c.x_m = x;
  c.y_m = y;
  c.force_n = force;
  c.orientation_rad = orientation;
  c.eccentricity = ecc;
  return s;
}

/// Unit proportional gains, no limits: the twist is J_s⁻¹·Δf.
TactileServoLawParams UnitLaw() {
  TactileServoLawParams p;
  p.set_point = Eigen::Vector4d(0, 0, 1.0, 0);
  p.pid.kp = Eigen::Vector4d::Ones();
  p.jacobian_scale << 1, 1, 1, 1, 1, 1;
  p.max_linear_m_s = 1e9;
  p.max_angular_rad_s = 1e9;
  return p;
}

TEST(InverseSensorJacobian, RowsMapEachFeatureToItsTwistComponent) {
  Vector6d scale;
  scale << 2, 3, 4, 5, 6, 7;
  const Eigen::Matrix<double, 6, 4> J = InverseSensorJacobian(scale);
  Eigen::Matrix<double, 6, 4> expected;
  expected << 2, 0, 0, 0,  // vx ← Δx
      0, 3, 0, 0,          // vy ← Δy
      0, 0, -4, 0,         // vz ← −ΔF (z outward: +z presses)
      0, -5, 0, 0,         // ωx ← −Δy
      6, 0, 0, 0,          // ωy ← Δx
      0, 0, 0, 7;          // ωz ← Δα
  EXPECT_EQ(J, expected);
}

// Each feature error alone, through the whole law, drives exactly its twist components,
// with the signs that reduce the error (frame convention in tactile_servo_law.h).
TEST(TactileServoLaw, EachFeatureErrorDrivesTheRightComponentWithTheRightSign) {
  struct Case {
    ContactSet contacts;
    Vector6d expected;
  };
  Vector6d centroid_x, centroid_y, force, axis;
  centroid_x << 0.002, 0, 0, 0, 0.002, 0;   // contact at +x: slide +x, roll +y
  centroid_y << 0, 0.003, 0, -0.003, 0, 0;  // contact at +y: slide +y, roll −x
  force << 0, 0, -0.5, 0, 0, 0;             // 0.5 N too much: retract (−z, away from it)
  axis << 0, 0, 0, 0, 0, 0.2;               // axis turned +0.2 rad: turn +z
  const Case cases[] = {
      {OneContact(0.002, 0, 1.0, 0), centroid_x},
      {OneContact(0, 0.003, 1.0, 0), centroid_y},
      {OneContact(0, 0, 1.5, 0), force},
      {OneContact(0, 0, 1.0, 0.2), axis},
  };
  for (const Case& c : cases) {
    TactileServoLaw law(UnitLaw());
    const TactileServoStep step = law.Update(c.contacts, 0);
    ASSERT_TRUE(step.in_contact);
    EXPECT_TRUE(step.twist.isApprox(c.expected, 1e-12)) << step.twist.transpose();
  }
  // Too little force presses in (+z, toward what it touches).
  TactileServoLaw law(UnitLaw());
  EXPECT_NEAR(law.Update(OneContact(0, 0, 0.4, 0), 0).twist[2], 0.6, 1e-12);
}

TEST(TactileServoLaw, ProjectorMasksComponents) {
  TactileServoLawParams p = UnitLaw();
  p.projector_diagonal << 0, 0, 1, 1, 1, 0;  // the paper's maintain phase
  TactileServoLaw law(p);
  const TactileServoStep step = law.Update(OneContact(0.002, 0.003, 1.5, 0.2), 0);
  Vector6d expected;
  expected << 0, 0, -0.5, -0.003, 0.002, 0;
  EXPECT_TRUE(step.twist.isApprox(expected, 1e-12)) << step.twist.transpose();
}

TEST(TactileServoLaw, OrientationErrorIsWrappedForASignFreeAxis) {
  const double pi = std::numbers::pi;
  TactileServoLawParams p = UnitLaw();
  p.set_point[3] = pi / 2 - 0.05;
  TactileServoLaw law(p);
  // Measured −π/2 + 0.05 is the same axis 0.1 rad past the set point, not 3.04 rad away.
  const TactileServoStep step = law.Update(OneContact(0, 0, 1.0, -pi / 2 + 0.05), 0);
  EXPECT_NEAR(step.error[3], 0.1, 1e-12);
  EXPECT_NEAR(step.twist[5], 0.1, 1e-12);
  // A round blob has no axis: no orientation command.
  TactileServoLaw round(UnitLaw());
  EXPECT_EQ(round.Update(OneContact(0, 0, 1.0, 1.0, 0.05), 0).twist[5], 0.0);
}

TEST(TactileServoLaw, RoundBlobHoldsTheOrientationDerivative) {
  TactileServoLawParams p = UnitLaw();
  p.pid.kp.setZero();
  p.pid.kd = Eigen::Vector4d(0, 0, 0, 1.0);
  TactileServoLaw law(p);
  law.Update(OneContact(0, 0, 1.0, 0.3), 0);
  law.Update(OneContact(0, 0, 1.0, -1.2, 0.05), 4'000'000);  // round: axis meaningless
  EXPECT_EQ(law.pid().derivative()[3], 0.0);
  law.Update(OneContact(0, 0, 1.0, 0.3), 8'000'000);  // the axis is back where it was
  EXPECT_EQ(law.pid().derivative()[3], 0.0);
}

TEST(TactileServoLaw, ContactLossResetsAndApproachSeeks) {
  TactileServoLawParams p = UnitLaw();
  p.pid.ki = Eigen::Vector4d::Ones();
  p.approach_speed_m_s = 0.003;
  TactileServoLaw law(p);
  law.Update(OneContact(0.01, 0, 2.0, 0), 0);
  law.Update(OneContact(0.01, 0, 2.0, 0), 4'000'000);
  EXPECT_GT(law.pid().integral()[0], 0.0);
  ContactSet none;
  const TactileServoStep lost = law.Update(none, 8'000'000);
  EXPECT_FALSE(lost.in_contact);
  EXPECT_TRUE(lost.pid_reset);
  EXPECT_EQ(law.pid().integral()[0], 0.0);
  Vector6d seek = Vector6d::Zero();
  seek[2] = 0.003;  // +z: toward what the sensor would touch
  EXPECT_EQ(lost.twist, seek);
  // A contact below min_force_n is no contact.
  EXPECT_FALSE(law.Update(OneContact(0, 0, 0.01, 0), 12'000'000).in_contact);
  // Re-contact starts fresh.
  const TactileServoStep back = law.Update(OneContact(0.01, 0, 2.0, 0), 16'000'000);
  EXPECT_TRUE(back.pid_reset);
  EXPECT_EQ(law.pid().integral()[0], 0.0);
}

TEST(TactileServoLaw, KeepsTrackedContactThenFallsBackToStrongest) {
  TactileServoLaw law(UnitLaw());
  ContactSet s = OneContact(0.001, 0, 1.0, 0, 0.8, 7);
  s.count = 2;
  s.contacts[1] = OneContact(-0.004, 0, 3.0, 0, 0.8, 9).contacts[0];
  EXPECT_EQ(law.Update(s, 0).contact_id, 9);  // strongest first
  s.contacts[0].force_n = 5.0;                // now 7 is stronger, but 9 is tracked
  const TactileServoStep kept = law.Update(s, 4'000'000);
  EXPECT_EQ(kept.contact_id, 9);
  EXPECT_FALSE(kept.pid_reset);
  s.count = 1;  // 9 gone
  const TactileServoStep switched = law.Update(s, 8'000'000);
  EXPECT_EQ(switched.contact_id, 7);
  EXPECT_TRUE(switched.pid_reset);
}

TEST(TactileServoLaw, TwistLimitsKeepDirection) {
  TactileServoLawParams p = UnitLaw();
  p.max_linear_m_s = 0.01;
  TactileServoLaw law(p);
  const TactileServoStep step = law.Update(OneContact(0.03, 0.04, 1.0, 0), 0);
  EXPECT_NEAR(step.twist.head<3>().norm(), 0.01, 1e-12);
  EXPECT_NEAR(step.twist[0] / step.twist[1], 0.75, 1e-12);
  EXPECT_TRUE(step.saturated);
}

}  // namespace
}  // namespace vtp
