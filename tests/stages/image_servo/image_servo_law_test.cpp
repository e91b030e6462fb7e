#include "stages/image_servo/image_servo_law.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/QR>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "tests/stages/image_servo/servo_scene.h"
#include "tests/testing/expect_config_error.h"

namespace vtp {
namespace {

using testing::LookAtCamera;
using testing::RunPointLoop;
using testing::StereoRig;

TEST(ImageServoLaw, JacobianMatchesNumericalDerivativeOfProjection) {
  const std::array<ServoCamera, 2> cams = StereoRig();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d p_W(u(rng), u(rng), u(rng));
    for (const ServoCamera& c : cams) {
      const Eigen::Matrix<double, 2, 3> J = PointImageJacobian(c, c.X_WC.inverse() * p_W);
      Eigen::Matrix<double, 2, 3> J_num;
      const double h = 1e-6;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d dp = h * Eigen::Vector3d::Unit(k);
        J_num.col(k) = (ProjectPoint(c, p_W + dp) - ProjectPoint(c, p_W - dp)) / (2 * h);
      }
      // Entries are ~1000 px/m; central differences are good to ~1e-6 of that.
      EXPECT_LT((J - J_num).cwiseAbs().maxCoeff(), 1e-4 * J.cwiseAbs().maxCoeff())
          << "trial " << trial << "\nJ =\n"
          << J << "\nnumerical =\n"
          << J_num;
    }
  }
}

TEST(ImageServoLaw, TriangulationRecoversThePoint) {
  const std::array<ServoCamera, 2> cams = StereoRig();
  const Eigen::Vector3d p_W(0.03, -0.02, 0.05);
  Eigen::Vector3d got;
  ASSERT_TRUE(TriangulateMidpoint(cams, {ProjectPoint(cams[0], p_W), ProjectPoint(cams[1], p_W)},
                                  1e-3, got));
  EXPECT_LT((got - p_W).norm(), 1e-9);
  // The same camera twice: parallel rays, no triangulation.
  EXPECT_FALSE(TriangulateMidpoint(
      {cams[0], cams[0]}, {ProjectPoint(cams[0], p_W), ProjectPoint(cams[0], p_W)}, 1e-3, got));
}

TEST(ImageServoLaw, UndampedAwayFromSingularityIsThePseudoInverse) {
  const std::array<ServoCamera, 2> cams = StereoRig();
  ImageServoLaw law({}, cams);
  const Eigen::Vector3d p_W(0.02, 0.01, -0.03);
  StereoPoints pts;
  for (int i = 0; i < 2; ++i) {
    pts.robot_px[i] = ProjectPoint(cams[i], p_W);
    pts.target_px[i] = pts.robot_px[i] + Eigen::Vector2d(3.0 - i, 2.0 * i - 1.5);
  }
  const ImageServoCommand cmd = law.Compute(pts);
  ASSERT_TRUE(cmd.valid);
  EXPECT_TRUE(cmd.triangulated);
  EXPECT_EQ(cmd.damping, 0.0);
  EXPECT_GT(cmd.sigma_min, 0.05 * cmd.sigma_max);
  const Eigen::Matrix<double, 3, 4> pinv =
      Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, 4, 3>>(cmd.J).pseudoInverse();
  const Eigen::Vector3d expected = -law.params().gain_per_s * pinv * cmd.e_px;
  EXPECT_LT((cmd.v_W_m_s - expected).norm(), 1e-12 + 1e-9 * expected.norm());
  // J is the Jacobian at the robot point, whose depths it reports.
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(cmd.depth_m[i], (cams[i].X_WC.inverse() * p_W).z(), 1e-9);
  }
}

TEST(ImageServoLaw, DampingBoundsTheSpeedNearASingularConfiguration) {
  // Two cameras 0.1° apart look at the point: depth along the common ray is nearly
  // unobservable, so the exact pseudo-inverse asks for a huge velocity along it.
  const Eigen::Vector3d target(0, 0, 0);
  const double a = 0.1 * M_PI / 180;
  const std::array<ServoCamera, 2> cams = {
      LookAtCamera(Eigen::Vector3d(0.5, 0, 0.2), target),
      LookAtCamera(Eigen::Vector3d(0.5 * std::cos(a), 0.5 * std::sin(a), 0.2), target)};
  StereoPoints pts;
  for (int i = 0; i < 2; ++i) {
    pts.robot_px[i] = ProjectPoint(cams[i], target);
    // Errors that disagree between the cameras: no single point explains them.
    pts.target_px[i] = pts.robot_px[i] + Eigen::Vector2d(i == 0 ? 2.0 : -2.0, 1.0);
  }
  ImageServoLawParams exact;
  exact.singular_ratio = 0;  // never damp
  exact.max_speed_m_s = 1e6;
  ImageServoLawParams damped = exact;
  damped.singular_ratio = 0.05;
  damped.damping_ratio = 0.05;

  ImageServoLaw exact_law(exact, cams), damped_law(damped, cams);
  const ImageServoCommand u_exact = exact_law.Compute(pts);
  const ImageServoCommand u_damped = damped_law.Compute(pts);
  ASSERT_TRUE(u_exact.valid && u_damped.valid);
  EXPECT_LT(u_damped.sigma_min, 0.01 * u_damped.sigma_max) << "configuration is near singular";
  EXPECT_GT(u_damped.damping, 0.9 * damped.damping_ratio * u_damped.sigma_max);
  // Damped least squares: every direction's gain σ/(σ² + μ²) is at most 1/(2μ).
  const double bound = damped.gain_per_s * u_damped.error_norm_px / (2 * u_damped.damping);
  EXPECT_LE(u_damped.v_W_m_s.norm(), bound * (1 + 1e-9));
  EXPECT_GT(u_exact.v_W_m_s.norm(), 20 * u_damped.v_W_m_s.norm());
  std::printf("near-singular: sigma_min/sigma_max %.2e, |v| exact %.3f m/s, damped %.4f m/s\n",
              u_damped.sigma_min / u_damped.sigma_max, u_exact.v_W_m_s.norm(),
              u_damped.v_W_m_s.norm());
}

TEST(ImageServoLaw, SpeedLimitKeepsTheDirection) {
  const std::array<ServoCamera, 2> cams = StereoRig();
  ImageServoLawParams p;
  p.max_speed_m_s = 0.01;
  p.gain_per_s = 1e3;
  ImageServoLaw limited(p, cams);
  p.max_speed_m_s = 1e6;
  ImageServoLaw free(p, cams);
  StereoPoints pts;
  for (int i = 0; i < 2; ++i) {
    pts.robot_px[i] = ProjectPoint(cams[i], Eigen::Vector3d(0.01, 0.02, 0.0));
    pts.target_px[i] = ProjectPoint(cams[i], Eigen::Vector3d::Zero());
  }
  const ImageServoCommand a = limited.Compute(pts);
  const ImageServoCommand b = free.Compute(pts);
  EXPECT_TRUE(a.speed_limited);
  EXPECT_FALSE(b.speed_limited);
  EXPECT_NEAR(a.v_W_m_s.norm(), 0.01, 1e-12);
  EXPECT_NEAR(a.v_W_m_s.normalized().dot(b.v_W_m_s.normalized()), 1.0, 1e-12);
  // It heads from the robot point (0.01, 0.02, 0) to the target (0, 0, 0), to first order
  // in the 22 mm offset (within 2°).
  EXPECT_GT(a.v_W_m_s.normalized().dot(Eigen::Vector3d(-1, -2, 0).normalized()),
            std::cos(2 * M_PI / 180));
}

TEST(ImageServoLaw, ClosedLoopPointConvergesAndSignalsConvergence) {
  const std::array<ServoCamera, 2> cams = StereoRig();
  const testing::LoopResult r =
      RunPointLoop(cams, cams, {}, Eigen::Vector3d(0.06, -0.04, 0.05), Eigen::Vector3d::Zero());
  std::printf(
      "point loop: converged at step %d (error %.3f / %.3f px), 30 steps later %.3f / %.3f px, "
      "%.2f mm from target\n",
      r.converged_step, r.converged_camera_error_px[0], r.converged_camera_error_px[1],
      r.final_camera_error_px[0], r.final_camera_error_px[1], r.final_distance_m * 1e3);
  ASSERT_GE(r.converged_step, 0) << "never converged";
  // The goal is 0.5 px; the bounds are 2x the published figures (docs/vision.md: at the
  // event 0.023 / 0.185 px, 30 steps later 0.003 / 0.023 px).
  EXPECT_LT(r.converged_camera_error_px[0], 0.37);
  EXPECT_LT(r.converged_camera_error_px[1], 0.37);
  EXPECT_LT(r.final_camera_error_px[0], 0.05);
  EXPECT_LT(r.final_camera_error_px[1], 0.05);
  EXPECT_LT(r.speed_at_converged_m_s, 0.0005);
  EXPECT_EQ(r.converged_events, 1);
  EXPECT_EQ(r.resumed_events, 0);
  EXPECT_GE(r.speed_limited_steps, 1) << "the start is far enough to hit the limit";
  EXPECT_LE(r.max_speed_m_s, 0.05 + 1e-12);
}

TEST(ImageServoLaw, ClosedLoopConvergesWithCalibrationErrors) {
  // The error lives in the images, so an approximate Jacobian changes the path, not the
  // end point: focal lengths 8% off, each camera 3° and 2 cm off, fixed depth 30% off.
  const std::array<ServoCamera, 2> truth = StereoRig();
  std::array<ServoCamera, 2> model = truth;
  for (int i = 0; i < 2; ++i) {
    model[i].fx_px *= 1.08;
    model[i].fy_px *= 0.92;
    model[i].X_WC.rotate(
        Eigen::AngleAxisd(3 * M_PI / 180, Eigen::Vector3d(1, 1 - 2 * i, 0.5).normalized()));
    model[i].X_WC.pretranslate(Eigen::Vector3d(0.02, -0.02, 0.01));
  }
  for (double depth_m : {0.0, 0.8}) {  // the true depth is about 0.62 m
    ImageServoLawParams p;
    p.depth_m = depth_m;
    const testing::LoopResult r = RunPointLoop(truth, model, p, Eigen::Vector3d(-0.05, 0.05, 0.06),
                                               Eigen::Vector3d(0.01, 0, -0.01));
    std::printf(
        "miscalibrated loop (depth %s): converged at step %d (error %.3f / %.3f px), 30 steps "
        "later %.3f / %.3f px\n",
        depth_m > 0 ? "fixed" : "triangulated", r.converged_step, r.converged_camera_error_px[0],
        r.converged_camera_error_px[1], r.final_camera_error_px[0], r.final_camera_error_px[1]);
    ASSERT_GE(r.converged_step, 0) << "depth_m " << depth_m;
    // 2x the published (at the event 0.107 / 0.193 and 0.066 / 0.122 px; 30 steps later
    // at most 0.032 px); the goal is 0.5 px.
    EXPECT_LT(r.converged_camera_error_px[0], 0.39);
    EXPECT_LT(r.converged_camera_error_px[1], 0.39);
    EXPECT_LT(r.final_camera_error_px[0], 0.065);
    EXPECT_LT(r.final_camera_error_px[1], 0.065);
    EXPECT_LT(r.final_distance_m, 0.001);
  }
}

TEST(ConvergenceMonitor, FiresOnceAfterTheHoldAndResumesOnMotion) {
  ConvergenceMonitor m(0.0005, 0.1);
  using T = ConvergenceMonitor::Transition;
  const Eigen::Vector3d slow(0.0004, -0.0004, 0.0001);
  const Eigen::Vector3d fast(0.0, 0.0006, 0.0);  // one axis above: not quiet
  const std::int64_t ms = 1'000'000;
  EXPECT_EQ(m.Update(fast, true, 0), T::kNone);
  EXPECT_EQ(m.Update(slow, true, 10 * ms), T::kNone);
  EXPECT_EQ(m.Update(slow, true, 60 * ms), T::kNone);
  EXPECT_EQ(m.Update(fast, true, 70 * ms), T::kNone);  // restarts the hold
  EXPECT_EQ(m.Update(slow, true, 80 * ms), T::kNone);
  EXPECT_EQ(m.Update(slow, false, 120 * ms), T::kNone);  // no measurement: restarts too
  EXPECT_EQ(m.Update(slow, true, 130 * ms), T::kNone);
  EXPECT_EQ(m.Update(slow, true, 229 * ms), T::kNone);
  EXPECT_EQ(m.Update(slow, true, 230 * ms), T::kConverged);
  EXPECT_TRUE(m.converged());
  EXPECT_EQ(m.Update(slow, true, 300 * ms), T::kNone);
  EXPECT_EQ(m.Update(slow, false, 310 * ms), T::kNone);
  EXPECT_TRUE(m.converged());
  EXPECT_EQ(m.Update(fast, true, 320 * ms), T::kResumed);
  EXPECT_FALSE(m.converged());
}

TEST(ImageServoLaw, RejectsBadParameters) {
  EXPECT_NO_THROW(ValidateParams(ImageServoLawParams{}));
  ImageServoLawParams p;
  p.gain_per_s = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "gain_per_s",
                      "gain_per_s = 0: must be finite and > 0 1/s");
  p = {};
  p.max_speed_m_s = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "max_speed_m_s",
                      "max_speed_m_s = -1: must be finite and > 0 m/s");
  p = {};
  p.depth_m = std::nan("");
  EXPECT_CONFIG_ERROR(ValidateParams(p), "depth_m", "depth_m = nan: must be finite and >= 0 m");
  p = {};
  p.singular_ratio = 1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "singular_ratio",
                      "singular_ratio = 1: must be finite and < 1");
  p = {};
  p.damping_ratio = 1.5;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "damping_ratio", "damping_ratio = 1.5: must be in [0, 1]");
  p = {};
  p.min_ray_angle_sin = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "min_ray_angle_sin",
                      "min_ray_angle_sin = 0: must be finite and > 0");
  // The law's constructor checks them too.
  p = {};
  p.gain_per_s = 0;
  EXPECT_CONFIG_ERROR(ImageServoLaw(p, {}), "gain_per_s", "must be finite and > 0 1/s");
}

}  // namespace
}  // namespace vtp
