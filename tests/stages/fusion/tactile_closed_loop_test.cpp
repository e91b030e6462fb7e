// A closed tactile servo loop through the real stages, TactileServo → TwistFusion, on a
// tiny analytic plant: a flat sensor above a rigid rectangular pad whose top is the
// plane z_W = 0. The sensor is velocity controlled (it integrates the fused world
// twist); contact force = k·penetration, the contact centroid is the pad centre seen
// from the sensor, the contact axis the pad's yaw relative to the sensor's.
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "stages/fusion/feature_pid.h"
#include "stages/fusion/tactile_servo.h"
#include "stages/fusion/twist_fusion_stage.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

using vtp::testing::StageHarness;

constexpr std::int64_t kStepNs = 4'000'000;  // 250 Hz control
constexpr double kDt = 1e-9 * kStepNs;

/// R_WS of a sensor whose outward normal z_S is `normal_W` (±z_W), yawed by `yaw_rad`
/// about it: x_S = Rz(yaw)·x_W.
Eigen::Matrix3d Facing(const Eigen::Vector3d& normal_W, double yaw_rad) {
  const Eigen::Matrix3d flip =
      normal_W.z() < 0 ? Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).matrix()
                       : Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).matrix() * flip;
}

struct PadPlant {
  double stiffness_n_m = 2000;
  Eigen::Vector3d pad_center_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();  ///< out of the pad, toward the sensor
  Eigen::Vector3d axis_W = Eigen::Vector3d::UnitX();    ///< the pad's long axis
  /// > 0: the object is instead a sphere of this radius centred at pad_center_W; the
  /// contact is the foot of the perpendicular from its centre onto the sensor plane.
  double sphere_radius_m = 0;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();

  double Force() const {
    const double penetration = sphere_radius_m > 0
                                   ? sphere_radius_m - (X_WS.inverse() * pad_center_W).z()
                                   : normal_W.dot(pad_center_W - X_WS.translation());
    return penetration > 0 ? stiffness_n_m * penetration : 0.0;
  }
  ContactSet Contacts() const {
    ContactSet s;
    const double f = Force();
    if (f <= 0) return s;
    s.count = 1;
    ContactSet::Contact& c = s.contacts[0];
    const Eigen::Vector3d center_S = X_WS.inverse() * pad_center_W;
    const Eigen::Vector3d axis_S = X_WS.linear().transpose() * axis_W;
    c.id = 1;
    c.x_m = center_S.x();
    c.y_m = center_S.y();
    c.force_n = f;
    c.orientation_rad = WrapHalfOpen(std::atan2(axis_S.y(), axis_S.x()), std::numbers::pi);
    c.eccentricity = sphere_radius_m > 0 ? 0.0 : 0.8;  // a sphere makes a round blob
    return s;
  }
  void Move(const Twist& V_WS_W, double dt) {
    X_WS.translation() += V_WS_W.linear_m_s * dt;
    const Eigen::Vector3d w = V_WS_W.angular_rad_s * dt;
    if (w.norm() > 0) {
      X_WS.linear() = (Eigen::AngleAxisd(w.norm(), w.normalized()) * X_WS.linear()).eval();
    }
  }
};

struct Loop {
  TactileServoParams servo_params;
  TwistFusionParams fusion_params;
  PadPlant plant;

  struct Result {
    double settle_s = -1;  ///< last time force or centroid were outside their bands
    double force_n = 0;
    Eigen::Vector2d centroid_m = Eigen::Vector2d::Zero();
    double orientation_rad = 0;
    double peak_force_n = 0;
    int contact_step = -1;
  };

  Result Run(double seconds) {
    TactileServo servo(servo_params);
    TwistFusion fusion(fusion_params);
    StageHarness hs(servo), hf(fusion);
    hs.Watch<Twist>("twist");
    hf.Watch<Twist>("twist");
    Result r;
    const int steps = static_cast<int>(seconds / kDt);
    for (int k = 0; k < steps; ++k) {
      const std::int64_t t = k * kStepNs;
      hs.SetTimeNs(t);
      hf.SetTimeNs(t);
      const ContactSet contacts = plant.Contacts();
      if (contacts.count > 0 && r.contact_step < 0) r.contact_step = k;
      hs.Feed("contacts", contacts, t);
      hs.ProcessAll();
      SensorPose pose;
      pose.X_WS = Pose3::FromIsometry(plant.X_WS);
      hf.Feed("pose", pose, t);
      for (const Message<Twist>& m : hs.Drain<Twist>("twist")) hf.Feed("tactile", m.payload, t);
      hf.ProcessAll();
      const auto out = hf.Drain<Twist>("twist");
      EXPECT_EQ(out.size(), 1u);
      if (out.empty()) break;
      plant.Move(out.back().payload, kDt);

      const ContactSet now = plant.Contacts();
      r.peak_force_n = std::max(r.peak_force_n, plant.Force());
      const bool in_band = now.count == 1 &&
                           std::abs(now.contacts[0].force_n - servo_params.set_force_n) <=
                               0.05 * servo_params.set_force_n &&
                           std::hypot(now.contacts[0].x_m - servo_params.set_x_m,
                                      now.contacts[0].y_m - servo_params.set_y_m) <= 1e-4;
      if (!in_band) r.settle_s = (k + 1) * kDt;
    }
    const ContactSet end = plant.Contacts();
    if (end.count == 1) {
      r.force_n = end.contacts[0].force_n;
      r.centroid_m = {end.contacts[0].x_m, end.contacts[0].y_m};
      r.orientation_rad = end.contacts[0].orientation_rad;
    }
    return r;
  }
};

Loop DefaultLoop() {
  Loop loop;
  TactileServoParams& s = loop.servo_params;
  s.set_x_m = 0.002;
  s.set_y_m = -0.001;
  s.set_force_n = 1.0;
  s.set_orientation_rad = 0.1;
  // PI on an integrating plant: s² + kp·s + ki = (s + 3)², a critically damped 1/3 s
  // pole; P on force: kp·k = 0.005 m/(N s) · 2000 N/m = 10/s.
  s.kp = {6, 6, 0.005, 6};
  s.ki = {9, 9, 0, 9};
  s.approach_speed_m_s = 0.005;
  TwistFusionParams& f = loop.fusion_params;
  f.p_tact_diagonal = {1, 1, 1, 0, 0, 1};  // slide, press, turn; no rolling on a flat pad
  f.p_vis_diagonal = {0, 0, 0, 0, 0, 0};
  // Start 1 mm above the pad, 4 mm / −3 mm off its centre, yawed 0.3 rad.
  loop.plant.X_WS.translation() = Eigen::Vector3d(-0.004, 0.003, 0.001);
  loop.plant.X_WS.linear() = Facing(-Eigen::Vector3d::UnitZ(), 0.3);
  return loop;
}

TEST(TactileClosedLoop, ConvergesToForceCentroidAndOrientationSetPoints) {
  Loop loop = DefaultLoop();
  const Loop::Result r = loop.Run(8.0);
  ASSERT_GE(r.contact_step, 0);
  EXPECT_NEAR(r.contact_step * kDt, 0.2, 0.02);  // 1 mm at 5 mm/s, then contact
  EXPECT_NEAR(r.force_n, 1.0, 1e-4);
  EXPECT_NEAR(r.centroid_m.x(), 0.002, 1e-6);
  EXPECT_NEAR(r.centroid_m.y(), -0.001, 1e-6);
  EXPECT_NEAR(r.orientation_rad, 0.1, 1e-5);
  EXPECT_GT(r.settle_s, 0.2);
  EXPECT_LT(r.settle_s, 3.5);  // published 1.78 s (docs/fusion.md): 2x
  // The P force loop on an integrating plant: published peak 1.000 N, no overshoot.
  EXPECT_LT(r.peak_force_n, 1.02);
  std::printf(
      "closed loop: contact at %.3f s, settled (5 %% force, 0.1 mm) at %.3f s, "
      "peak force %.4f N; final errors: force %.2e N, centroid %.2e m, axis %.2e rad\n",
      r.contact_step * kDt, r.settle_s, r.peak_force_n, std::abs(r.force_n - 1.0),
      std::hypot(r.centroid_m.x() - 0.002, r.centroid_m.y() + 0.001),
      std::abs(r.orientation_rad - 0.1));
}

// The sensor facing up under a pad that hangs above it (the sensor frame turned π about
// x_W, the pad's surface normal −z_W): the same loop converges only if the fusion
// rotates the sensor-frame twist into the world correctly.
TEST(TactileClosedLoop, ConvergesWithTheSensorFacingUpUnderAPad) {
  Loop loop = DefaultLoop();
  loop.plant.normal_W = -Eigen::Vector3d::UnitZ();
  loop.plant.X_WS.linear() = Facing(Eigen::Vector3d::UnitZ(), 0.3);
  loop.plant.X_WS.translation() = Eigen::Vector3d(-0.004, 0.003, -0.001);
  const Loop::Result r = loop.Run(8.0);
  EXPECT_NEAR(r.contact_step * kDt, 0.2, 0.02);
  EXPECT_NEAR(r.force_n, 1.0, 1e-4);
  EXPECT_NEAR(r.centroid_m.x(), 0.002, 1e-6);
  EXPECT_NEAR(r.centroid_m.y(), -0.001, 1e-6);
  EXPECT_NEAR(r.orientation_rad, 0.1, 1e-5);
}

// Rolling (the ωx ← Δy, ωy ← −Δx rows) on a sphere of radius ρ = 20 mm, the paper's
// maintain-phase projector P_tact = diag(0,0,1,1,1,0): no sliding, so the contact point
// can only reach its set point by rolling the sensor over the sphere. With the rows'
// scale 1/ρ, rolling moves the contact at exactly the PID's commanded rate.
TEST(TactileClosedLoop, RollingOnASphereBringsTheContactToItsSetPoint) {
  Loop loop = DefaultLoop();
  const double rho = 0.02;
  loop.plant.sphere_radius_m = rho;
  loop.servo_params.jacobian_scale = {1, 1, 1, 1 / rho, 1 / rho, 1};
  loop.fusion_params.p_tact_diagonal = {0, 0, 1, 1, 1, 0};
  loop.plant.X_WS = Eigen::Isometry3d::Identity();
  loop.plant.X_WS.linear() = Facing(-Eigen::Vector3d::UnitZ(), 0);
  // Facing down (y_S = −y_W): the contact starts at (−4, 3) mm in S.
  loop.plant.X_WS.translation() = Eigen::Vector3d(0.004, 0.003, rho + 0.001);
  const Loop::Result r = loop.Run(8.0);
  EXPECT_NEAR(r.contact_step * kDt, 0.2, 0.02);
  EXPECT_NEAR(r.force_n, 1.0, 1e-4);
  EXPECT_NEAR(r.centroid_m.x(), 0.002, 1e-6);
  EXPECT_NEAR(r.centroid_m.y(), -0.001, 1e-6);
  EXPECT_LT(r.settle_s, 5.0);
  // Rolled, not slid: the contact moved 7.2 mm on the sensor, so the sensor tilted by
  // about 7.2 mm / ρ = 0.36 rad, and its origin stayed near the sphere's surface.
  const Eigen::Vector3d z_S = loop.plant.X_WS.linear().col(2);  // outward: toward the sphere
  EXPECT_NEAR(std::acos(-z_S.z()), std::hypot(0.006, 0.004) / rho, 0.03);
  EXPECT_NEAR(loop.plant.X_WS.translation().norm(), rho + 0.0005, 0.002);
  std::printf("rolling: settled at %.3f s, tilt %.3f rad, final centroid error %.2e m\n",
              r.settle_s, std::acos(-z_S.z()),
              std::hypot(r.centroid_m.x() - 0.002, r.centroid_m.y() + 0.001));
}

// The force loop's gain scales with the contact stiffness; with ±30 % stiffness (a
// mis-calibrated force reading) the P force loop still settles on the set point.
TEST(TactileClosedLoop, RobustToStiffnessErrors) {
  for (const double scale : {0.7, 1.3}) {
    Loop loop = DefaultLoop();
    loop.plant.stiffness_n_m *= scale;
    const Loop::Result r = loop.Run(8.0);
    EXPECT_NEAR(r.force_n, 1.0, 1e-4) << scale;
    EXPECT_NEAR(r.centroid_m.x(), 0.002, 1e-6) << scale;
    EXPECT_LT(r.settle_s, 5.0) << scale;
  }
}

// Lifted off mid-run (contact lost), the servo resets, re-approaches and converges again.
TEST(TactileClosedLoop, RecoversAfterContactLoss) {
  Loop loop = DefaultLoop();
  const Loop::Result first = loop.Run(4.0);
  EXPECT_NEAR(first.force_n, 1.0, 1e-3);
  loop.plant.X_WS.translation().z() += 0.002;  // lifted 2 mm: no contact
  loop.plant.X_WS.translation().x() += 0.003;
  const Loop::Result again = loop.Run(6.0);
  EXPECT_NEAR(again.contact_step * kDt, 0.3, 0.02);  // 1.5 mm above at 5 mm/s
  EXPECT_NEAR(again.force_n, 1.0, 1e-4);
  EXPECT_NEAR(again.centroid_m.x(), 0.002, 1e-6);
}

}  // namespace
}  // namespace vtp
