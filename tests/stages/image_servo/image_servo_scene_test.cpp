// The image servo closed through rendered images: a stereo CameraSimModel draws the
// scene, SsdPatchTracker follows three textured patches in each camera (two fingertips
// and the object's end), ImageServo turns the tracked centres into a twist, and the
// fingertips move by that twist for one frame. Accuracy is judged on the simulator's
// truth, not on what the tracker reports.

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "pipeline/params.h"
#include "stages/camera_sim/camera_sim_model.h"
#include "stages/camera_sim/scene_trajectory.h"
#include "stages/image_servo/image_servo.h"
#include "stages/ssd/ssd_patch_tracker.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

constexpr int kTarget = 0;  // CameraSim patch slots
constexpr int kFingerLeft = 1;
constexpr int kFingerRight = 2;
constexpr std::array<const char*, 3> kNames = {"object_end", "finger_left", "finger_right"};

std::string Numbers(std::initializer_list<double> xs) {
  std::ostringstream s;
  s.precision(17);
  for (double x : xs) s << x << " ";
  return s.str();
}

CameraSimParams SceneParams() {
  CameraSimParams p;
  p.stereo = true;
  p.stereo_baseline_m = 0.1;
  p.stereo_vergence_rad = 0.2;  // both axes meet near the object at 0.5 m
  p.noise_sigma = 2;
  p.supersample = 2;
  p.marker_x_m = -0.05;  // keep the marker clear of the fingertips' path
  p.patches[kTarget].name = kNames[kTarget];
  p.patches[kTarget].trajectory.x_m = 0.06;  // on the object (z = 0.5 m)
  for (int k : {kFingerLeft, kFingerRight}) {
    PatchParams& f = p.patches[static_cast<std::size_t>(k)];
    f.name = kNames[static_cast<std::size_t>(k)];
    f.attach = "camera";  // poses in W; the test moves them
    f.trajectory.z_m = 0.5;
  }
  ValidateParams(p);
  return p;
}

struct SceneLoop {
  int converged_step = -1;
  std::array<double, 2> error_at_converged_px{};  ///< true fingertip midpoint vs true target
  double distance_at_converged_m = 0;             ///< robot point vs the target's centre
  double start_error_px = 0;
  int invalid_pairs = 0;
};

SceneLoop RunScene(const Eigen::Vector3d& start_W, int max_steps) {
  CameraSimModel model(SceneParams());
  const Eigen::Isometry3d X_WC2 = model.X_WC(1);
  const Eigen::Quaterniond q2(X_WC2.linear());

  ImageServoParams sp;
  sp.robot_patches = "finger_left finger_right";
  sp.target_patch = "object_end";
  sp.camera1_xyz_m = "0 0 0";
  sp.camera2_xyz_m =
      Numbers({X_WC2.translation().x(), X_WC2.translation().y(), X_WC2.translation().z()});
  sp.camera2_quat_wxyz = Numbers({q2.w(), q2.x(), q2.y(), q2.z()});
  ImageServo servo(sp);
  testing::StageHarness h(servo);
  h.Watch<Twist>("twist");
  h.Watch<ServoStatus>("status");
  h.Watch<ServoEvent>("events");

  const Eigen::Vector3d finger(0.025, 0, 0);  // fingertips 25 mm either side of the point
  Eigen::Vector3d p_W = start_W;
  const double dt_s = 1.0 / 30;

  std::array<std::array<ssd::SsdPatchTracker, 3>, 2> trackers = [] {
    ssd::SsdOptions o;
    o.warp = WarpKind::kAffine;
    std::array<ssd::SsdPatchTracker, 3> row = {ssd::SsdPatchTracker(o), ssd::SsdPatchTracker(o),
                                               ssd::SsdPatchTracker(o)};
    return std::array<std::array<ssd::SsdPatchTracker, 3>, 2>{row, row};
  }();
  // Tracked point − true centre at frame 0, per camera and patch: the template box sits on
  // whole pixels, the patch centre does not. Removing it makes "the tracked point" the
  // patch centre, which is what the truth reports.
  std::array<std::array<Eigen::Vector2d, 3>, 2> offset{};

  SceneLoop r;
  cv::Mat image;
  CameraTruth truth;
  for (int step = 0; step < max_steps; ++step) {
    const double t_s = step * dt_s;
    const auto t_ns = static_cast<std::int64_t>(std::llround(t_s * 1e9));
    h.SetTimeNs(t_ns);
    CameraSimModel::ScenePoses poses = model.PosesAt(t_s);
    for (int k : {kFingerLeft, kFingerRight}) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = FacingRotation(0, 0, 0);
      X.translation() = p_W + (k == kFingerLeft ? -finger : finger);
      poses.X_WP[static_cast<std::size_t>(k)] = X;
    }
    std::array<CameraTruth, 2> truths;
    for (int c = 0; c < 2; ++c) {
      model.Render(c, poses, t_s, step, image, truth);
      truths[static_cast<std::size_t>(c)] = truth;
      TrackedPatches out;
      out.camera_id = static_cast<std::uint32_t>(c);
      for (int k = 0; k < 3; ++k) {
        ssd::SsdPatchTracker& tracker =
            trackers[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)];
        const Eigen::Vector2d centre = truth.patches[static_cast<std::size_t>(k)].center_px;
        if (step == 0) {
          const cv::Rect box(static_cast<int>(std::lround(centre.x())) - 10,
                             static_cast<int>(std::lround(centre.y())) - 10, 20, 20);
          tracker.Init(image, box);
        }
        const ssd::SsdPatchResult& result = tracker.Track(image);
        if (step == 0) {
          offset[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)] =
              result.center_px - centre;
        }
        TrackedPatches::Patch& patch = out.patches[static_cast<std::size_t>(out.count++)];
        patch.name.assign(kNames[static_cast<std::size_t>(k)]);
        patch.center_px =
            result.center_px - offset[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)];
        patch.converged = result.converged;
        patch.residual = result.residual;
      }
      h.Feed(c == 0 ? "patches1" : "patches2", out, t_ns);
    }
    h.ProcessAll();
    const auto twists = h.Drain<Twist>("twist");
    const auto status = h.Drain<ServoStatus>("status");
    if (twists.size() != 1 || status.size() != 1) {
      ADD_FAILURE() << "step " << step << ": expected one twist and one status";
      return r;
    }
    if (step == 0) r.start_error_px = status[0].payload.error_norm_px;
    for (const auto& e : h.Drain<ServoEvent>("events")) {
      if (e.payload.kind != ServoEvent::Kind::kConverged || r.converged_step >= 0) continue;
      r.converged_step = step;
      for (std::size_t c = 0; c < 2; ++c) {
        const CameraTruth& t = truths[c];
        const Eigen::Vector2d mid =
            0.5 * (t.patches[kFingerLeft].center_px + t.patches[kFingerRight].center_px);
        r.error_at_converged_px[c] = (mid - t.patches[kTarget].center_px).norm();
      }
      r.distance_at_converged_m = (p_W - poses.X_WP[kTarget].translation()).norm();
    }
    if (r.converged_step >= 0) break;
    p_W += twists[0].payload.linear_m_s * dt_s;
  }
  r.invalid_pairs = static_cast<int>(servo.invalid_pairs());
  return r;
}

TEST(ImageServoScene, FingertipsServoedOntoTheObjectThroughRenderedImagesAndSsd) {
  const SceneLoop r = RunScene(Eigen::Vector3d(0.066, 0.06, 0.46), 300);
  std::printf(
      "CameraSim + SSD loop: start |e| %.1f px, converged at step %d (%.2f s), true error "
      "%.3f / %.3f px, %.2f mm from the target\n",
      r.start_error_px, r.converged_step, r.converged_step / 30.0, r.error_at_converged_px[0],
      r.error_at_converged_px[1], r.distance_at_converged_m * 1e3);
  EXPECT_GT(r.start_error_px, 50);
  ASSERT_GE(r.converged_step, 0) << "never converged";
  EXPECT_EQ(r.invalid_pairs, 0) << "the tracker lost a patch";
  // 2x the published 0.157 / 0.162 px and 1.40 mm (docs/vision.md; the goal is 0.5 px).
  EXPECT_LT(r.error_at_converged_px[0], 0.33);
  EXPECT_LT(r.error_at_converged_px[1], 0.33);
  // A 0.1 m baseline at 0.5 m (11°) resolves depth to ~6 mm per pixel of disparity
  // (σ_min of J ≈ 170 px/m), so a fraction of a pixel is a millimetre or so in depth.
  EXPECT_LT(r.distance_at_converged_m, 0.0028);
}

}  // namespace
}  // namespace vtp
