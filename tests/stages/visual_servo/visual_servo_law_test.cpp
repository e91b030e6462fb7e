#include "stages/visual_servo/visual_servo_law.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "tests/stages/visual_servo/kinematic_sim.h"
#include "tests/testing/expect_config_error.h"

namespace vtp {
namespace {

using testing::Integrate;
using testing::MakePose;

constexpr double kDt = 0.004;  // 250 Hz control
constexpr double kPi = std::numbers::pi;

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(VisualServoLaw, ApproachReachesStandoffPointWithNormalAligned) {
  const Eigen::Isometry3d X_WO =
      MakePose({0.30, -0.10, 0.05}, Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  Eigen::Isometry3d X_WS =
      MakePose({0.0, 0.1, 0.3}, Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitX()));
  ApproachTarget target;
  target.p_target_O_m = {0.01, 0.02, 0.03};
  target.direction_O = {0, 0, -1};
  target.standoff_m = 0.005;
  VisualServoGains gains;
  gains.max_speed_m_s = 0.2;
  const Eigen::Vector3d n_des = X_WO.linear() * target.direction_O;
  const Eigen::Vector3d p_goal = X_WO * target.p_target_O_m - target.standoff_m * n_des;

  const VisualServoCommand first = ApproachTwist(X_WO, X_WS, target, gains);
  // Sign and frame: the world velocity points from the sensor toward the goal, and the
  // world angular velocity turns the normal toward n_des (d/dt (n·n_des) > 0).
  EXPECT_GT(first.v_W_m_s.dot(p_goal - X_WS.translation()), 0);
  EXPECT_NEAR(first.v_W_m_s.normalized().dot((p_goal - X_WS.translation()).normalized()), 1.0,
              1e-12);
  EXPECT_GT(first.w_W_rad_s.cross(X_WS.linear().col(2)).dot(n_des), 0);

  for (int i = 0; i < 2500; ++i) {  // 10 s
    const VisualServoCommand c = ApproachTwist(X_WO, X_WS, target, gains);
    Integrate(X_WS, c.v_W_m_s, c.w_W_rad_s, kDt);
  }
  EXPECT_LT((X_WS.translation() - p_goal).norm(), 1e-5);
  EXPECT_LT(AngleBetween(X_WS.linear().col(2), n_des), 1e-4);
}

TEST(VisualServoLaw, ApproachRespectsSpeedLimits) {
  const Eigen::Isometry3d X_WO = MakePose({1, 0, 0}, Eigen::AngleAxisd::Identity());
  const Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  VisualServoGains gains;
  gains.max_speed_m_s = 0.03;
  gains.max_angular_speed_rad_s = 0.2;
  const VisualServoCommand c = ApproachTwist(X_WO, X_WS, ApproachTarget{}, gains);
  EXPECT_NEAR(c.v_W_m_s.norm(), 0.03, 1e-12);
  EXPECT_NEAR(c.w_W_rad_s.norm(), 0.2, 1e-12);  // normal +z onto -z: θ = π
  EXPECT_TRUE(c.speed_limited);
  EXPECT_NEAR(c.v_W_m_s.normalized().x(), 1.0, 1e-12);
}

TEST(VisualServoLaw, SlerpAngularVelocityAlignsNormal) {
  const Eigen::Vector3d target = Eigen::Vector3d(0.2, -0.5, 0.8).normalized();
  for (const Eigen::Vector3d& start :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(-target)}) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), start).toRotationMatrix();
    const double theta0 = AngleBetween(X.linear().col(2), target);
    double previous = theta0;
    bool monotone = true;
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d w = SlerpAngularVelocity(X.linear().col(2), target, 2.0);
      // Slerp turns about the common perpendicular: ω ⟂ both vectors (or the antiparallel axis).
      EXPECT_NEAR(w.dot(target), 0.0, 1e-9);
      Integrate(X, Eigen::Vector3d::Zero(), w, kDt);
      const double theta = AngleBetween(X.linear().col(2), target);
      monotone = monotone && theta <= previous + 1e-12;
      previous = theta;
    }
    EXPECT_TRUE(monotone);
    EXPECT_LT(previous, 1e-6) << "start " << start.transpose();
    // Exponential decay at the gain: θ(t) = θ0·e^(−k t); after 1 s, 2 % of theta0.
  }
  const Eigen::Vector3d w =
      SlerpAngularVelocity(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 3.0);
  EXPECT_NEAR(w.z(), 3.0 * kPi / 2, 1e-12);  // +x onto +y: +z, θ = π/2
  EXPECT_NEAR(w.head<2>().norm(), 0.0, 1e-12);
}

TEST(VisualServoLaw, MaintainAdjustSlidesContactToTargetInTangentPlane) {
  const Eigen::Isometry3d X_WO =
      MakePose({0.2, 0.1, 0.0}, Eigen::AngleAxisd(0.4, Eigen::Vector3d(0, 1, 1).normalized()));
  Eigen::Isometry3d X_WS =
      MakePose({0.25, 0.05, 0.1}, Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, 0.3, 0).normalized()));
  const Eigen::Vector3d p_c_S(0.004, -0.003, 0);  // fingertip: the contact moves with S
  // A target on the sensor's tangent plane through the contact, 2 cm away.
  const Eigen::Vector3d tangent_W = X_WS.linear() * Eigen::Vector3d(0.6, 0.8, 0);
  const Eigen::Vector3d target_W = X_WS * p_c_S + 0.02 * tangent_W;
  const Eigen::Vector3d target_O = X_WO.inverse() * target_W;
  const Eigen::Vector3d n_W = X_WS.linear().col(2);
  VisualServoGains gains;

  const VisualServoCommand first = MaintainAdjustTwist(X_WO, X_WS, p_c_S, target_O, gains);
  // v_S = R_SW e_W: in the sensor frame the slide is along +(0.6, 0.8, 0).
  const Eigen::Vector3d v_S = X_WS.linear().transpose() * first.v_W_m_s;
  EXPECT_NEAR(v_S.x(), gains.position_gain_per_s * 0.02 * 0.6, 1e-12);
  EXPECT_NEAR(v_S.y(), gains.position_gain_per_s * 0.02 * 0.8, 1e-12);
  EXPECT_NEAR(v_S.z(), 0.0, 1e-12);
  EXPECT_EQ(first.w_W_rad_s, Eigen::Vector3d::Zero());

  for (int i = 0; i < 1500; ++i) {
    const VisualServoCommand c = MaintainAdjustTwist(X_WO, X_WS, p_c_S, target_O, gains);
    EXPECT_NEAR(c.v_W_m_s.dot(n_W), 0.0, 1e-12);  // never pushes along the normal
    Integrate(X_WS, c.v_W_m_s, c.w_W_rad_s, kDt);
  }
  EXPECT_LT((X_WS * p_c_S - target_W).norm(), 1e-6);
}

TEST(VisualServoLaw, MaintainAdjustIgnoresNormalComponentOfTheError) {
  const Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  // normal +z
  const VisualServoCommand c =
      MaintainAdjustTwist(X_WO, X_WS, Eigen::Vector3d::Zero(), {0.01, 0, 0.05}, VisualServoGains{});
  EXPECT_NEAR(c.v_W_m_s.x(), 0.02, 1e-12);
  EXPECT_EQ(c.v_W_m_s.z(), 0.0);
  EXPECT_NEAR(c.position_error_m, 0.01, 1e-12);
}

TEST(VisualServoLaw, InHandMovesHeldObjectToTargetWithContactFixedInObject) {
  const Eigen::Isometry3d X_WO0 =
      MakePose({0.3, 0.0, 0.1}, Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  Eigen::Isometry3d X_WS =
      MakePose({0.3, -0.03, 0.1}, Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitX()));
  const Eigen::Isometry3d X_SO = X_WS.inverse() * X_WO0;  // rigid grasp
  const Eigen::Vector3d p_c_S(0.002, 0.001, 0);
  const Eigen::Vector3d p_c_O = X_WO0.inverse() * (X_WS * p_c_S);
  const Eigen::Isometry3d X_WO_desired =
      MakePose({0.4, 0.05, 0.2}, Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.3, 1, 0.2).normalized()) *
                                     Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  VisualServoGains gains;
  gains.max_speed_m_s = 0.1;

  for (int i = 0; i < 3000; ++i) {
    const Eigen::Isometry3d X_WO = X_WS * X_SO;  // the object moves with the sensor
    const VisualServoCommand c = InHandTwist(X_WO, X_WS, p_c_S, p_c_O, X_WO_desired, gains);
    // The twist moved to the contact is the law's contact velocity: the contact moves
    // straight toward p_c^w' = X_WO_des·p_c^o (rigid transport, sign and frame).
    const Eigen::Vector3d p_c_W = X_WS * p_c_S;
    const Eigen::Vector3d v_contact = c.v_W_m_s + c.w_W_rad_s.cross(p_c_W - X_WS.translation());
    const Eigen::Vector3d to_goal = X_WO_desired * p_c_O - p_c_W;
    if (to_goal.norm() > 1e-6) {
      EXPECT_NEAR(v_contact.normalized().dot(to_goal.normalized()), 1.0, 1e-9);
    }
    Integrate(X_WS, c.v_W_m_s, c.w_W_rad_s, kDt);
    // The contact stays where it was in the object frame.
    EXPECT_LT(((X_WS * X_SO).inverse() * (X_WS * p_c_S) - p_c_O).norm(), 1e-9);
  }
  const Eigen::Isometry3d X_WO = X_WS * X_SO;
  EXPECT_LT((X_WO.translation() - X_WO_desired.translation()).norm(), 1e-5);
  EXPECT_LT(RotationLog(X_WO_desired.linear() * X_WO.linear().transpose()).norm(), 1e-5);
}

TEST(VisualServoLaw, InHandTracksAMovingTarget) {
  // Translating the target at constant velocity u: the P law lags by u / k_p.
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d X_SO = MakePose({0, 0, 0.02}, Eigen::AngleAxisd::Identity());
  const Eigen::Vector3d p_c_S = Eigen::Vector3d::Zero();
  const Eigen::Vector3d p_c_O(0, 0, -0.02);
  const Eigen::Vector3d u(0.01, 0, 0);
  VisualServoGains gains;
  double lag = 0;
  for (int i = 0; i < 2500; ++i) {
    const double t = i * kDt;
    Eigen::Isometry3d X_WO_desired = X_SO;
    X_WO_desired.translation() += u * t;
    const VisualServoCommand c = InHandTwist(X_WS * X_SO, X_WS, p_c_S, p_c_O, X_WO_desired, gains);
    Integrate(X_WS, c.v_W_m_s, c.w_W_rad_s, kDt);
    lag = (X_WO_desired.translation() - (X_WS * X_SO).translation()).x();
  }
  EXPECT_NEAR(lag, u.x() / gains.position_gain_per_s, 1e-4);
}

TEST(VisualServoLaw, ExplorationProfileIsSShaped) {
  ExplorationProfile p;
  p.amplitude_m = 0.004;
  p.pitch_m = 0.01;
  p.speed_m_s = 0.005;
  const double period_s = p.pitch_m / p.speed_m_s;
  int sign_changes = 0;
  double max_abs_eta = 0;
  double previous_eta = 0;
  double previous_xi = -1;
  for (int i = 1; i <= 4000; ++i) {  // 4 periods
    const double t = i * 4 * period_s / 4000;
    const ExplorationProfile::Sample s = p.At(t);
    if (i > 1 && (s.eta_m > 0) != (previous_eta > 0) && std::abs(s.eta_m - previous_eta) > 0)
      ++sign_changes;
    max_abs_eta = std::max(max_abs_eta, std::abs(s.eta_m));
    EXPECT_GT(s.xi_m, previous_xi);  // always advancing along the track
    // Velocities are the time derivatives of the path.
    const ExplorationProfile::Sample ahead = p.At(t + 1e-6);
    EXPECT_NEAR((ahead.eta_m - s.eta_m) / 1e-6, s.eta_dot_m_s, 1e-5);
    EXPECT_NEAR((ahead.xi_m - s.xi_m) / 1e-6, s.xi_dot_m_s, 1e-6);
    previous_eta = s.eta_m;
    previous_xi = s.xi_m;
  }
  EXPECT_GE(sign_changes, 7);  // two per period
  EXPECT_LE(sign_changes, 8);
  EXPECT_LE(max_abs_eta, p.amplitude_m + 1e-15);
  EXPECT_GT(max_abs_eta, 0.99 * p.amplitude_m);

  p.length_m = 0.02;  // back and forth within [0, length]
  for (int i = 0; i < 2000; ++i) {
    const ExplorationProfile::Sample s = p.At(i * 0.01);
    EXPECT_GE(s.xi_m, 0);
    EXPECT_LE(s.xi_m, p.length_m + 1e-15);
  }
  EXPECT_GT(p.At(0.5 * p.length_m / p.speed_m_s).xi_dot_m_s, 0);
  EXPECT_LT(p.At(1.5 * p.length_m / p.speed_m_s).xi_dot_m_s, 0);
}

TEST(VisualServoLaw, ExploreTwistTracesTheSOnTheObject) {
  // A fingertip on a face of the object (object z = the face normal, sensor normal into it).
  const Eigen::Isometry3d X_WO =
      MakePose({0.3, 0.1, 0}, Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  Eigen::Isometry3d X_WS =
      X_WO * MakePose({0, 0, 0.001}, Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d p_c_S = Eigen::Vector3d::Zero();
  ExplorationPath path;
  path.profile.amplitude_m = 0.004;
  path.profile.pitch_m = 0.01;
  path.profile.speed_m_s = 0.005;
  path.start_O_m = Eigen::Vector3d(0, 0, 0.001);
  VisualServoGains gains;
  gains.position_gain_per_s = 10;
  double max_error = 0;
  int sign_changes = 0;
  double previous_y = 0;
  for (int i = 0; i < 2000; ++i) {  // 8 s, 4 periods
    const double t = i * kDt;
    const VisualServoCommand c = ExploreTwist(X_WO, X_WS, p_c_S, path, t, gains);
    Integrate(X_WS, c.v_W_m_s, c.w_W_rad_s, kDt);
    const Eigen::Vector3d p_O = X_WO.inverse() * (X_WS * p_c_S);
    max_error = std::max(max_error, (p_O - path.PointAt(t + kDt)).norm());
    if (i > 0 && (p_O.y() > 0) != (previous_y > 0)) ++sign_changes;
    previous_y = p_O.y();
    EXPECT_NEAR(p_O.z(), 0.001, 1e-12);  // slides in the face plane
  }
  EXPECT_LT(max_error, 2e-4);  // feed-forward: tracking error only from the Euler step
  EXPECT_GE(sign_changes, 7);
}

TEST(VisualServoLaw, ParameterErrorsNameTheFieldAndTheRule) {
  VisualServoGains g;
  EXPECT_NO_THROW(ValidateParams(g));
  g.max_speed_m_s = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(g), "max_speed_m_s",
                      "max_speed_m_s = 0: must be finite and > 0 m/s");
  g = {};
  g.orientation_gain_per_s = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(g), "orientation_gain_per_s",
                      "orientation_gain_per_s = -1: must be finite and >= 0 1/s");
  ExplorationProfile p;
  EXPECT_NO_THROW(ValidateParams(p));
  p.pitch_m = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "pitch_m", "pitch_m = -1: must be finite and > 0 m");
  p = {};
  p.speed_m_s = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "speed_m_s", "speed_m_s = 0: must be finite and > 0 m/s");
  p = {};
  p.length_m = -0.1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "length_m", "length_m = -0.1: must be finite and >= 0 m");
}

}  // namespace
}  // namespace vtp
