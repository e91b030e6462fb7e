#include "stages/image_servo/image_servo.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/vision/camera_model.h"
#include "tests/stages/image_servo/servo_scene.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"
#include "tests/testing/temp_path.h"

namespace vtp {
namespace {

using testing::StageHarness;

std::string Xyz(const Eigen::Isometry3d& X) {
  std::ostringstream s;
  s.precision(17);
  s << X.translation().x() << " " << X.translation().y() << " " << X.translation().z();
  return s.str();
}

std::string QuatWxyz(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  std::ostringstream s;
  s.precision(17);
  s << q.w() << ", " << q.x() << ", " << q.y() << ", " << q.z();
  return s.str();
}

/// Stage parameters for the test rig: two fingertips around the robot point, the target
/// a patch of its own.
ImageServoParams RigParams(const std::array<ServoCamera, 2>& rig) {
  ImageServoParams p;
  p.robot_patches = "finger_left, finger_right";
  p.target_patch = "object_end";
  p.camera1_xyz_m = Xyz(rig[0].X_WC);
  p.camera1_quat_wxyz = QuatWxyz(rig[0].X_WC);
  p.camera2_xyz_m = Xyz(rig[1].X_WC);
  p.camera2_quat_wxyz = QuatWxyz(rig[1].X_WC);
  return p;
}

/// What an SsdTracker would report for the scene: every point projected (with the
/// camera's distortion) by `model` at pose X_WC.
TrackedPatches Patches(std::uint32_t camera_id, const CameraModel& model,
                       const Eigen::Isometry3d& X_WC,
                       std::initializer_list<std::pair<const char*, Eigen::Vector3d>> points) {
  TrackedPatches out;
  out.camera_id = camera_id;
  for (const auto& [name, p_W] : points) {
    TrackedPatches::Patch& patch = out.patches[static_cast<std::size_t>(out.count++)];
    patch.name.assign(name);
    patch.center_px = model.Project(X_WC.inverse() * p_W);
    patch.converged = true;
  }
  return out;
}

struct StageLoop {
  int steps = 0;
  int converged_step = -1;
  int converged_events = 0;
  int resumed_events = 0;
  double speed_at_converged_m_s = 0;
  std::array<double, 2> error_at_converged_px{};  ///< fingertip midpoint vs target, true pixels
  double error_norm_at_converged_px = 0;          ///< as the stage reported it
  bool frames_ok = true;
};

/// Closes the loop through the stage: the robot point moves by each twist for one frame.
StageLoop RunStageLoop(ImageServo& servo, const std::array<CameraModel, 2>& truth_models,
                       const std::array<ServoCamera, 2>& rig, Eigen::Vector3d p_W,
                       const Eigen::Vector3d& target_W, int max_steps = 600) {
  StageHarness h(servo);
  h.Watch<Twist>("twist");
  h.Watch<ServoStatus>("status");
  h.Watch<ServoEvent>("events");
  const double dt_s = 1.0 / 30;
  const Eigen::Vector3d finger(0, 0.012, 0);  // fingertips ±12 mm about the robot point
  StageLoop r;
  for (int step = 0; step < max_steps; ++step) {
    const auto t_ns = static_cast<std::int64_t>(std::llround(step * dt_s * 1e9));
    h.SetTimeNs(t_ns);
    for (int i = 0; i < 2; ++i) {
      const TrackedPatches patches =
          Patches(static_cast<std::uint32_t>(i), truth_models[static_cast<std::size_t>(i)],
                  rig[static_cast<std::size_t>(i)].X_WC,
                  {{"object_end", target_W},
                   {"finger_left", p_W + finger},
                   {"finger_right", p_W - finger}});
      h.Feed(i == 0 ? "patches1" : "patches2", patches, t_ns);
    }
    h.ProcessAll();
    const auto twists = h.Drain<Twist>("twist");
    const auto statuses = h.Drain<ServoStatus>("status");
    if (twists.size() != 1 || statuses.size() != 1) {
      r.frames_ok = false;
      return r;
    }
    const Twist& v = twists[0].payload;
    r.frames_ok = r.frames_ok && v.body.view() == "robot_point" && v.base.view() == "world" &&
                  v.expressed_in.view() == "world" && twists[0].origin_ns == t_ns &&
                  statuses[0].payload.valid;
    for (const auto& e : h.Drain<ServoEvent>("events")) {
      if (e.payload.kind == ServoEvent::Kind::kConverged) {
        ++r.converged_events;
        if (r.converged_step < 0) {
          r.converged_step = step;
          r.speed_at_converged_m_s = v.linear_m_s.cwiseAbs().maxCoeff();
          r.error_norm_at_converged_px = statuses[0].payload.error_norm_px;
          for (int i = 0; i < 2; ++i) {
            const CameraModel& m = truth_models[static_cast<std::size_t>(i)];
            const Eigen::Isometry3d X_CW = rig[static_cast<std::size_t>(i)].X_WC.inverse();
            const Eigen::Vector2d mid =
                0.5 * (m.Project(X_CW * (p_W + finger)) + m.Project(X_CW * (p_W - finger)));
            r.error_at_converged_px[static_cast<std::size_t>(i)] =
                (mid - m.Project(X_CW * target_W)).norm();
          }
          max_steps = std::min(max_steps, step + 30);
        }
      } else {
        ++r.resumed_events;
      }
    }
    p_W += v.linear_m_s * dt_s;
    r.steps = step + 1;
  }
  return r;
}

TEST(ImageServo, ClosedLoopOnFingertipPatchesConverges) {
  const std::array<ServoCamera, 2> rig = testing::StereoRig();
  const std::array<CameraModel, 2> models = {CameraModel::Pinhole(640, 480, 600),
                                             CameraModel::Pinhole(640, 480, 600)};
  ImageServo servo(RigParams(rig));
  const StageLoop r = RunStageLoop(servo, models, rig, Eigen::Vector3d(0.05, 0.06, -0.04),
                                   Eigen::Vector3d(0.0, -0.01, 0.01));
  std::printf("stage loop: converged at step %d, error %.3f / %.3f px (|e| %.3f px)\n",
              r.converged_step, r.error_at_converged_px[0], r.error_at_converged_px[1],
              r.error_norm_at_converged_px);
  ASSERT_TRUE(r.frames_ok) << "one twist and one valid status per pair, frames filled";
  ASSERT_GE(r.converged_step, 0);
  EXPECT_EQ(r.converged_events, 1);
  EXPECT_EQ(r.resumed_events, 0);
  EXPECT_LT(r.speed_at_converged_m_s, 0.0005);
  // 2x the published 0.214 / 0.198 px (docs/vision.md; the goal is 0.5 px).
  EXPECT_LT(r.error_at_converged_px[0], 0.43);
  EXPECT_LT(r.error_at_converged_px[1], 0.43);
  EXPECT_EQ(servo.unpaired_frames(), 0u);
  EXPECT_EQ(servo.invalid_pairs(), 0u);
}

TEST(ImageServo, UndistortsWithTheCameraFilesModel) {
  // Strong barrel distortion, read from OpenCV calibration YAML. Servoing on the raw
  // pixels would still converge in the image (the error is zero only at the target), so
  // check what undistortion buys: the Jacobian's depth agrees with the true point.
  const std::array<ServoCamera, 2> rig = testing::StereoRig();
  std::array<CameraModel, 2> models;
  ImageServoParams p = RigParams(rig);
  for (int i = 0; i < 2; ++i) {
    CameraModel m = CameraModel::Pinhole(640, 480, 600 + 20 * i);
    m.distortion = {-0.25, 0.08, 0.001, -0.0005, 0};
    const std::string path = testing::TempPath("camera" + std::to_string(i + 1) + ".yaml");
    SaveCameraModel(m, path);
    (i == 0 ? p.camera1_file : p.camera2_file) = path;
    models[static_cast<std::size_t>(i)] = m;
  }
  ImageServo servo(p);
  StageHarness h(servo);
  h.Watch<ServoStatus>("status");
  h.Watch<Twist>("twist");
  const Eigen::Vector3d robot_W(0.10, -0.12, 0.08);  // off-centre: 2-4 px of distortion
  const Eigen::Vector3d finger(0, 0.012, 0);
  for (int i = 0; i < 2; ++i) {
    h.Feed(i == 0 ? "patches1" : "patches2",
           Patches(i, models[static_cast<std::size_t>(i)], rig[static_cast<std::size_t>(i)].X_WC,
                   {{"object_end", Eigen::Vector3d::Zero()},
                    {"finger_left", robot_W + finger},
                    {"finger_right", robot_W - finger}}),
           0);
  }
  h.ProcessAll();
  const auto status = h.Drain<ServoStatus>("status");
  ASSERT_EQ(status.size(), 1u);
  ASSERT_TRUE(status[0].payload.valid);
  EXPECT_TRUE(status[0].payload.triangulated);
  // The midpoint of the fingertips' images is not quite the image of their midpoint;
  // at 12 mm and 0.6 m that is well under a millimetre.
  EXPECT_LT((status[0].payload.robot_W_m - robot_W).norm(), 0.3e-3)
      << status[0].payload.robot_W_m.transpose();
  // And the velocity points from the robot point toward the target.
  const auto twist = h.Drain<Twist>("twist");
  ASSERT_EQ(twist.size(), 1u);
  EXPECT_GT(twist[0].payload.linear_m_s.normalized().dot(-robot_W.normalized()), 0.95);

  // The closed loop converges through the distortion as well.
  ImageServo servo2(p);
  const StageLoop r = RunStageLoop(servo2, models, rig, robot_W, Eigen::Vector3d::Zero());
  std::printf("distorted stage loop: converged at step %d, error %.3f / %.3f px\n",
              r.converged_step, r.error_at_converged_px[0], r.error_at_converged_px[1]);
  ASSERT_TRUE(r.frames_ok);
  ASSERT_GE(r.converged_step, 0);
  // 2x the published 0.070 / 0.215 px (the goal is 0.5 px).
  EXPECT_LT(r.error_at_converged_px[0], 0.43);
  EXPECT_LT(r.error_at_converged_px[1], 0.43);
}

TEST(ImageServo, PairsCamerasByOriginTimeAndDropsTheUnpaired) {
  const std::array<ServoCamera, 2> rig = testing::StereoRig();
  ImageServoParams p = RigParams(rig);
  p.pair_tolerance_s = 0.002;
  ImageServo servo(p);
  StageHarness h(servo);
  h.Watch<Twist>("twist");
  const CameraModel m = CameraModel::Pinhole(640, 480, 600);
  auto feed = [&](int camera, std::int64_t t_ns) {
    h.Feed(camera == 0 ? "patches1" : "patches2",
           Patches(camera, m, rig[static_cast<std::size_t>(camera)].X_WC,
                   {{"object_end", Eigen::Vector3d::Zero()},
                    {"finger_left", Eigen::Vector3d(0.02, 0.01, 0)},
                    {"finger_right", Eigen::Vector3d(0.02, -0.01, 0)}}),
           t_ns);
  };
  const std::int64_t ms = 1'000'000;
  feed(0, 0);
  feed(0, 33 * ms);  // camera 2 missed the frame at 0
  feed(1, 34 * ms);  // within 2 ms of camera 1's 33 ms
  feed(1, 66 * ms);
  feed(0, 70 * ms);  // 4 ms off: no pair; camera 2's older one is dropped
  feed(1, 100 * ms);
  feed(0, 101 * ms);
  h.ProcessAll();
  const auto twists = h.Drain<Twist>("twist");
  ASSERT_EQ(twists.size(), 2u);
  EXPECT_EQ(twists[0].origin_ns, 33 * ms);  // the older of the pair
  EXPECT_EQ(twists[1].origin_ns, 100 * ms);
  EXPECT_EQ(servo.unpaired_frames(), 3u);  // camera 1 at 0 and 70 ms, camera 2 at 66 ms
}

TEST(ImageServo, LostPatchGivesAZeroTwistAndAnInvalidStatus) {
  const std::array<ServoCamera, 2> rig = testing::StereoRig();
  ImageServo servo(RigParams(rig));
  StageHarness h(servo);
  h.Watch<Twist>("twist");
  h.Watch<ServoStatus>("status");
  const CameraModel m = CameraModel::Pinhole(640, 480, 600);
  const Eigen::Vector3d a(0.02, 0.01, 0), b(0.02, -0.01, 0);
  TrackedPatches p1 =
      Patches(0, m, rig[0].X_WC,
              {{"object_end", Eigen::Vector3d::Zero()}, {"finger_left", a}, {"finger_right", b}});
  TrackedPatches p2 =
      Patches(1, m, rig[1].X_WC,
              {{"object_end", Eigen::Vector3d::Zero()}, {"finger_left", a}, {"finger_right", b}});
  h.Feed("patches1", p1, 0);
  h.Feed("patches2", p2, 0);
  p2.patches[1].converged = false;  // the tracker lost finger_left in camera 2
  h.Feed("patches1", p1, 33'000'000);
  h.Feed("patches2", p2, 33'000'000);
  p2.patches[1].converged = true;
  p2.patches[2].center_px.x() = std::nan("");  // a malformed centre: counted as bad input
  h.Feed("patches1", p1, 66'000'000);
  h.Feed("patches2", p2, 66'000'000);
  p2.count = 2;  // finger_right missing altogether
  h.Feed("patches1", p1, 99'000'000);
  h.Feed("patches2", p2, 99'000'000);
  h.ProcessAll();
  const auto twists = h.Drain<Twist>("twist");
  const auto status = h.Drain<ServoStatus>("status");
  ASSERT_EQ(twists.size(), 4u);
  ASSERT_EQ(status.size(), 4u);
  EXPECT_TRUE(status[0].payload.valid);
  EXPECT_GT(twists[0].payload.linear_m_s.norm(), 0.001);
  for (int k = 1; k < 4; ++k) {
    EXPECT_FALSE(status[static_cast<std::size_t>(k)].payload.valid) << k;
    EXPECT_EQ(twists[static_cast<std::size_t>(k)].payload.linear_m_s.norm(), 0.0) << k;
  }
  EXPECT_EQ(servo.invalid_pairs(), 3u);
  EXPECT_EQ(servo.metrics().bad_inputs.Get(), 1u);
}

TEST(ImageServoParams, DefaultsValidateAndBadValuesNameTheirField) {
  EXPECT_NO_THROW(ValidateParams(ImageServoParams{}));
  ImageServoParams p;
  p.robot_patches = " , ";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "robot_patches", "must name 1 to 8 patches");
  p = {};
  p.robot_patches = std::string(32, 'r');
  EXPECT_CONFIG_ERROR(ValidateParams(p), "robot_patches", "is longer than 31 characters");
  p = {};
  p.target1_px = "320";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "target1_px",
                      "must be 2 numbers separated by spaces or commas");
  p = {};
  p.target2_px = "320 x";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "target2_px", "'x' is not a finite number");
  p = {};
  p.camera2_quat_wxyz = "1 0 0 0.5";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "camera2_quat_wxyz", "must be a unit quaternion");
  p = {};
  p.camera1_xyz_m = "0 0 abc";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "camera1_xyz_m", "'abc' is not a finite number");
  p = {};
  p.target_patch = "robot";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "target_patch",
                      "target_patch = \"robot\": must not be one of robot_patches");
  p = {};
  p.target_patch = std::string(32, 't');
  EXPECT_CONFIG_ERROR(ValidateParams(p), "target_patch", "must be at most 31 characters");
  p = {};
  p.focal_length_px = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "focal_length_px",
                      "focal_length_px = 0: must be finite and > 0 px");
  p = {};
  p.width_px = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "width_px", "width_px = 0: must be > 0 px");
  p = {};
  p.height_px = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "height_px", "height_px = -1: must be > 0 px");
  p = {};
  p.law.gain_per_s = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "gain_per_s",
                      "gain_per_s = -1: must be finite and > 0 1/s");
  p = {};
  p.converge_speed_m_s = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "converge_speed_m_s",
                      "converge_speed_m_s = 0: must be finite and > 0 m/s");
  p = {};
  p.converge_hold_s = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "converge_hold_s",
                      "converge_hold_s = -1: must be finite and >= 0 s");
  p = {};
  p.pair_tolerance_s = 1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "pair_tolerance_s",
                      "pair_tolerance_s = 1: must be finite and < 1 s");
  p = {};
  p.body_frame = "";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "body_frame", "must be 1 to 31 characters");
  p = {};
  p.world_frame = std::string(32, 'w');
  EXPECT_CONFIG_ERROR(ValidateParams(p), "world_frame", "must be 1 to 31 characters");
}

TEST(ImageServo, MissingCameraFileIsAConfigErrorAtStart) {
  ImageServoParams p;
  p.camera2_file = testing::TempPath("does_not_exist.yaml");
  ImageServo servo(p);
  try {
    servo.Start();
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "camera2_file");
    EXPECT_NE(std::string(e.what()).find("does_not_exist.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vtp
