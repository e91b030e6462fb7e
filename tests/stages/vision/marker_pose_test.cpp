// MarkerPose against CameraSim's ground truth: accuracy over a moving, noisy sequence,
// no pose flip, tracking mode equal to full-frame detection, several markers, and the
// stage through the harness.
#include "stages/marker/marker_pose.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/camera_sim/camera_sim_model.h"
#include "stages/marker/marker_detector.h"
#include "stages/marker/marker_pose_estimator.h"
#include "stages/marker/marker_tracker.h"
#include "stages/vision/image_pool.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

constexpr double kDeg = M_PI / 180;

/// A 40 mm 36h11 tag at 0.5 m in 640x480, f = 600 px, moving in x, y and tilt, noise 2.
CameraSimParams Scene() {
  CameraSimParams p;
  p.width_px = 640;
  p.height_px = 480;
  p.focal_length_px = 600;
  p.noise_sigma = 2;
  p.marker_dictionary = "DICT_APRILTAG_36h11";
  p.marker_id = 0;
  p.marker_size_m = 0.04;
  p.object.motion = "sinusoidal";
  p.object.z_m = 0.5;
  p.object.roll_rad = 0.35;
  p.object.pitch_rad = -0.25;
  p.object.amplitude_x_m = 0.05;
  p.object.amplitude_y_m = 0.03;
  p.object.amplitude_roll_rad = 0.2;
  p.object.amplitude_pitch_rad = 0.2;
  p.object.amplitude_yaw_rad = 0.3;
  p.object.period_s = 3;
  for (PatchParams& patch : p.patches) patch.name.clear();
  return p;
}

struct Frame {
  cv::Mat image;
  CameraTruth truth;
};

std::vector<Frame> Render(CameraSimParams params, int frames) {
  ValidateParams(params);
  CameraSimModel model(params);
  std::vector<Frame> out(static_cast<std::size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    const double t = i / params.rate_hz;
    model.Render(0, model.PosesAt(t), t, i, out[static_cast<std::size_t>(i)].image,
                 out[static_cast<std::size_t>(i)].truth);
  }
  return out;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

struct PoseRun {
  std::vector<MarkerPose> poses;
  int tracked = 0;
};

PoseRun Estimate(const std::vector<Frame>& frames, const CameraModel& camera, bool tracking,
                 MarkerBackend backend = MarkerBackend::kAruco,
                 CornerRefinement refinement = CornerRefinement::kEdges) {
  MarkerDetectorOptions options;
  options.backend = backend;
  options.refinement.method = refinement;
  MarkerDetector detector(options);
  MarkerTrackerOptions track;
  track.enabled = tracking;
  MarkerTracker tracker(detector, track);
  MarkerPoseEstimator estimator(camera.CameraMatrix(), camera.DistortionCoefficients(),
                                {ObjectMarker{0, 0.04, Eigen::Isometry3d::Identity()}}, 0.04, {});
  PoseRun run;
  std::vector<DetectedMarker> found;
  for (const Frame& f : frames) {
    tracker.Detect(f.image, found);
    run.tracked += tracker.tracked() ? 1 : 0;
    MarkerPose pose;
    estimator.Estimate(found, pose);
    run.poses.push_back(pose);
  }
  return run;
}

struct Accuracy {
  double median_t_m = 0, median_r_rad = 0, max_r_rad = 0;
  int valid = 0;
  int flips = 0;  ///< frame-to-frame rotation changes 5 deg beyond the truth's
};

Accuracy Measure(const std::vector<Frame>& frames, const PoseRun& run) {
  Accuracy a;
  std::vector<double> t, r;
  const MarkerPose* previous = nullptr;
  const CameraTruth* previous_truth = nullptr;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const MarkerPose& p = run.poses[i];
    const CameraTruth& truth = frames[i].truth;
    if (!p.valid) {
      previous = nullptr;
      continue;
    }
    ++a.valid;
    const Eigen::Isometry3d X = p.markers[0].X_CM.ToIsometry();
    const Eigen::Isometry3d T = truth.markers[0].X_CM.ToIsometry();
    t.push_back((X.translation() - T.translation()).norm());
    r.push_back(RotationAngleRad(X.linear(), T.linear()));
    a.max_r_rad = std::max(a.max_r_rad, r.back());
    if (previous != nullptr) {
      const double step =
          RotationAngleRad(previous->markers[0].X_CM.ToIsometry().linear(), X.linear());
      const double true_step =
          RotationAngleRad(previous_truth->markers[0].X_CM.ToIsometry().linear(), T.linear());
      if (step > true_step + 5 * kDeg) ++a.flips;
    }
    previous = &p;
    previous_truth = &truth;
  }
  a.median_t_m = Median(t);
  a.median_r_rad = Median(r);
  return a;
}

TEST(MarkerPose, SimulatedSequenceMeetsAccuracyWithoutFlips) {
  const CameraSimParams params = Scene();
  const std::vector<Frame> frames = Render(params, 90);
  CameraSimModel model(params);
  for (const auto& [name, backend, refinement] :
       {std::tuple{"aruco+edges", MarkerBackend::kAruco, CornerRefinement::kEdges},
        std::tuple{"apriltag+edges", MarkerBackend::kAprilTag, CornerRefinement::kEdges}}) {
    SCOPED_TRACE(name);
    const PoseRun run = Estimate(frames, model.camera(0), /*tracking=*/true, backend, refinement);
    const Accuracy a = Measure(frames, run);
    std::printf("%s: %d/%zu valid, median t %.3f mm, median r %.3f deg, max r %.3f deg, flips %d\n",
                name, a.valid, frames.size(), a.median_t_m * 1e3, a.median_r_rad / kDeg,
                a.max_r_rad / kDeg, a.flips);
    EXPECT_EQ(a.valid, static_cast<int>(frames.size()));
    // The goals are 1 mm, 0.3° and no frame over 10°; the bounds are 2x the published
    // figures (docs/vision.md: 0.086 / 0.100 mm, 0.084 / 0.080°, worst 0.30 / 0.30°).
    EXPECT_LE(a.median_t_m, 0.2e-3);
    EXPECT_LE(a.median_r_rad, 0.17 * kDeg);
    EXPECT_LE(a.max_r_rad, 0.6 * kDeg);
    EXPECT_EQ(a.flips, 0);
  }
}

TEST(MarkerPose, EdgeRefinementBeatsScaledSubpixAndNone) {
  const CameraSimParams params = Scene();
  const std::vector<Frame> frames = Render(params, 45);
  CameraSimModel model(params);
  double t_mm[3];
  const CornerRefinement methods[] = {CornerRefinement::kEdges, CornerRefinement::kSubpix,
                                      CornerRefinement::kNone};
  for (int m = 0; m < 3; ++m) {
    const Accuracy a = Measure(
        frames, Estimate(frames, model.camera(0), false, MarkerBackend::kAruco, methods[m]));
    t_mm[m] = a.median_t_m * 1e3;
  }
  std::printf("median translation error: edges %.3f mm, subpix %.3f mm, none %.3f mm\n", t_mm[0],
              t_mm[1], t_mm[2]);
  EXPECT_LT(t_mm[0], t_mm[1]);
  EXPECT_LT(t_mm[0], t_mm[2]);
}

TEST(MarkerPose, TrackingGivesTheFullFramePoses) {
  const CameraSimParams params = Scene();
  const std::vector<Frame> frames = Render(params, 60);
  CameraSimModel model(params);
  const PoseRun full = Estimate(frames, model.camera(0), false);
  const PoseRun tracked = Estimate(frames, model.camera(0), true);
  EXPECT_EQ(full.tracked, 0);
  EXPECT_GE(tracked.tracked, 55);  // all but the first frame, unless a region missed
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ASSERT_EQ(full.poses[i].valid, tracked.poses[i].valid) << "frame " << i;
    if (!full.poses[i].valid) continue;
    const Eigen::Isometry3d a = full.poses[i].X_CO.ToIsometry();
    const Eigen::Isometry3d b = tracked.poses[i].X_CO.ToIsometry();
    EXPECT_LT((a.translation() - b.translation()).norm(), 1e-4) << "frame " << i;
    EXPECT_LT(RotationAngleRad(a.linear(), b.linear()), 0.05 * kDeg) << "frame " << i;
  }
}

TEST(MarkerPose, TrackingFallsBackToTheFullFrameOnAJump) {
  CameraSimParams params = Scene();
  params.object.motion = "static";
  std::vector<Frame> frames = Render(params, 3);
  params.object.x_m = 0.12;  // the marker jumps 140 px: outside the predicted region
  const std::vector<Frame> jumped = Render(params, 1);
  frames.push_back(jumped[0]);
  CameraSimModel model(params);
  MarkerDetector detector(MarkerDetectorOptions{});
  MarkerTracker tracker(detector, MarkerTrackerOptions{});
  std::vector<DetectedMarker> found;
  std::vector<bool> tracked;
  for (const Frame& f : frames) {
    tracker.Detect(f.image, found);
    ASSERT_EQ(found.size(), 1u);
    tracked.push_back(tracker.tracked());
    EXPECT_NEAR(found[0].corners[0].x, f.truth.markers[0].corners_px[0].x(), 0.3);
  }
  EXPECT_EQ(tracked, (std::vector<bool>{false, true, true, false}));
}

TEST(MarkerPose, TwoMarkersOnOneObjectCombine) {
  CameraSimParams params = Scene();
  params.marker_x_m = -0.03;
  params.marker_2.id = 5;
  params.marker_2.size_m = 0.03;
  params.marker_2.x_m = 0.03;
  params.marker_2.yaw_rad = 0.5;
  const std::vector<Frame> frames = Render(params, 30);
  CameraSimModel model(params);
  MarkerPoseParams p;
  p.marker_ids = "0,5";
  p.marker_sizes_m = "0.04,0.03";
  p.marker_offsets = "-0.03,0,0,0,0,0; 0.03,0,0,0,0,0.5";
  ValidateParams(p);
  MarkerDetector detector(MarkerDetectorOptions{});
  MarkerTracker tracker(detector, MarkerTrackerOptions{});
  MarkerPoseEstimator estimator(model.camera(0).CameraMatrix(),
                                model.camera(0).DistortionCoefficients(),
                                ObjectMarkersFromParams(p), 0.04, {});
  std::vector<double> t, r;
  std::vector<DetectedMarker> found;
  for (const Frame& f : frames) {
    tracker.Detect(f.image, found);
    MarkerPose pose;
    ASSERT_TRUE(estimator.Estimate(found, pose));
    EXPECT_EQ(pose.marker_count, 2);
    const Eigen::Isometry3d X = pose.X_CO.ToIsometry(), T = f.truth.X_CO.ToIsometry();
    t.push_back((X.translation() - T.translation()).norm());
    r.push_back(RotationAngleRad(X.linear(), T.linear()));
  }
  std::printf("two markers: median t %.3f mm, median r %.3f deg\n", Median(t) * 1e3,
              Median(r) / kDeg);
  EXPECT_LE(Median(t), 0.14e-3);      // measured 0.069 mm (the goal: 1 mm)
  EXPECT_LE(Median(r), 0.11 * kDeg);  // measured 0.053° (the goal: 0.3°)
}

TEST(MarkerPose, StageEmitsObjectAndWorldPoses) {
  const CameraSimParams params = Scene();
  const std::vector<Frame> frames = Render(params, 10);
  CameraSimModel model(params);
  MarkerPoseParams p;
  p.marker_ids = "0";
  p.object = "tube";
  p.X_WC = "0.1,0,0,0,0,0";
  ValidateParams(p);
  MarkerPoseStage stage(p);
  testing::StageHarness h(stage);
  h.Watch<MarkerPose>("poses");
  auto pool = ImagePool::Create({640, 480, 1}, 2);
  CameraFrame bad;  // no image: counted, skipped
  h.Feed("frames", bad);
  h.ProcessAll();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    CameraFrame f;
    f.camera_id = 4;
    f.index = static_cast<std::int64_t>(i);
    f.intrinsics = model.camera(0);
    f.image = pool->Acquire();
    ASSERT_FALSE(f.image.empty());
    frames[i].image.copyTo(f.image.MutableView());
    h.Feed("frames", f);
    h.ProcessAll();
  }
  const auto out = h.Drain<MarkerPose>("poses");
  ASSERT_EQ(out.size(), frames.size());
  EXPECT_EQ(stage.metrics().bad_inputs.Get(), 1u);
  EXPECT_GE(stage.tracked_frames(), frames.size() - 1);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const MarkerPose& m = out[i].payload;
    ASSERT_TRUE(m.valid);
    EXPECT_EQ(m.camera_id, 4u);
    EXPECT_EQ(std::string(m.object.view()), "tube");
    EXPECT_TRUE(m.has_world);
    EXPECT_NEAR((m.X_WO.translation_m - m.X_CO.translation_m).x(), 0.1, 1e-9);
    EXPECT_LT((m.X_CO.translation_m - frames[i].truth.X_CO.translation_m).norm(), 2e-3);
    EXPECT_LT(m.reprojection_error_px, 0.5);
  }
}

TEST(MarkerPose, ParametersAreValidated) {
  auto invalid = [](auto change, const char* field, const char* rule) {
    SCOPED_TRACE(rule);
    MarkerPoseParams p;
    change(p);
    EXPECT_CONFIG_ERROR(ValidateParams(p), field, rule);
  };
  invalid([](MarkerPoseParams& p) { p.detector = "sift"; }, "detector",
          "detector = \"sift\": must be one of: aruco, apriltag");
  invalid([](MarkerPoseParams& p) { p.corner_refinement = "magic"; }, "corner_refinement",
          "corner_refinement = \"magic\": must be one of: edges, subpix, none");
  invalid([](MarkerPoseParams& p) { p.subpix_window_cells = 1.5; }, "subpix_window_cells",
          "subpix_window_cells = 1.5: must be finite and <= 1");
  invalid([](MarkerPoseParams& p) { p.apriltag_quad_decimate = 0.5; }, "apriltag_quad_decimate",
          "apriltag_quad_decimate = 0.5: must be finite and >= 1");
  invalid([](MarkerPoseParams& p) { p.marker_size_m = 0; }, "marker_size_m",
          "marker_size_m = 0: must be finite and > 0 m");
  invalid([](MarkerPoseParams& p) { p.tracking_margin_sides = 0; }, "tracking_margin_sides",
          "tracking_margin_sides = 0: must be finite and > 0");
  invalid([](MarkerPoseParams& p) { p.full_frame_every = -1; }, "full_frame_every",
          "full_frame_every = -1: must be >= 0");
  invalid([](MarkerPoseParams& p) { p.max_reprojection_error_px = 0; }, "max_reprojection_error_px",
          "max_reprojection_error_px = 0: must be finite and > 0 px");
  invalid([](MarkerPoseParams& p) { p.ambiguity_ratio = 0.5; }, "ambiguity_ratio",
          "ambiguity_ratio = 0.5: must be finite and >= 1");
  invalid([](MarkerPoseParams& p) { p.dictionary = "DICT_5X5_7"; }, "dictionary",
          "must be a predefined dictionary when it starts with DICT_");
  invalid(
      [](MarkerPoseParams& p) {
        p.detector = "apriltag";
        p.dictionary = "DICT_7X7_50";
      },
      "dictionary",
      "must be DICT_APRILTAG_*, or a 4x4, 5x5 or 6x6 dictionary, with detector apriltag");
  invalid([](MarkerPoseParams& p) { p.X_WC = "1,2,3"; }, "X_WC",
          "X_WC = '1,2,3': expected 6 numbers x,y,z,roll,pitch,yaw");
  invalid([](MarkerPoseParams& p) { p.X_WC = "1,2,3,0,0,z"; }, "X_WC", "'z' is not a number");
  invalid([](MarkerPoseParams& p) { p.marker_ids = "0,x"; }, "marker_ids",
          "marker_ids = '0,x': 'x' is not a number");
  invalid([](MarkerPoseParams& p) { p.marker_ids = "1,1"; }, "marker_ids",
          "marker_ids = 1,1: lists an id twice");
  invalid([](MarkerPoseParams& p) { p.marker_ids = "1.5"; }, "marker_ids",
          "ids are non-negative integers");
  invalid([](MarkerPoseParams& p) { p.marker_offsets = "0,0,0,0,0,0"; }, "marker_ids",
          "marker_offsets and marker_sizes_m need marker_ids");
  invalid(
      [](MarkerPoseParams& p) {
        p.marker_ids = "1,2";
        p.marker_offsets = "0,0,0,0,0,0";
      },
      "marker_offsets", "needs one pose per marker id (2)");
  invalid(
      [](MarkerPoseParams& p) {
        p.marker_ids = "1,2";
        p.marker_sizes_m = "0.04,0";
      },
      "marker_sizes_m", "sizes must be > 0");
  MarkerPoseParams ok;
  ok.marker_ids = "1, 2";
  ok.marker_offsets = "0,0,0,0,0,0; 0.05,0,0,0,0,1.57";
  EXPECT_NO_THROW(ValidateParams(ok));
  EXPECT_EQ(ObjectMarkersFromParams(ok).size(), 2u);
}

}  // namespace
}  // namespace vtp
