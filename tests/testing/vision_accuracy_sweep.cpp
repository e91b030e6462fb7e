#include "tests/testing/vision_accuracy_sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "pipeline/params.h"
#include "stages/camera_sim/camera_sim_model.h"
#include "stages/camera_sim/scene_trajectory.h"
#include "stages/marker/marker_pose.h"
#include "stages/ssd/ssd_patch_tracker.h"
#include "stages/ssd/ssd_warp.h"
#include "stages/vision/image_pool.h"
#include "tests/testing/stage_harness.h"

namespace vtp::testing {
namespace {

constexpr double kMarkerSizeM = 0.08;
constexpr double kPatchSizeM = 0.06;
constexpr int kMaxTemplatePx = 48;
constexpr int kMinTemplatePx = 8;

/// The i-th point (i ≥ 1) of the van der Corput sequence in `base`: spread in [0, 1).
double Spread(int i, int base) {
  double f = 1, r = 0;
  for (; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

CameraSimParams SweepCamera(const CameraMismatch& mismatch) {
  CameraSimParams p;
  p.width_px = 1280;
  p.height_px = 720;
  p.focal_length_px = 900;
  p.noise_sigma = 2;
  p.supersample = 2;
  p.mismatch = mismatch;
  p.marker_dictionary = "DICT_APRILTAG_36h11";
  p.marker_id = 0;
  p.marker_size_m = kMarkerSizeM;
  for (PatchParams& patch : p.patches) patch.name.clear();
  return p;
}

/// Frame k's object pose: at distance d along the optical axis, off it by up to 0.15·d,
/// tilted by θ about an in-plane axis whose direction turns with k, yawed.
Eigen::Isometry3d ObjectPose(const VisionCondition& c, int k) {
  const double d = c.distance_m;
  const double azimuth = 2 * M_PI * Spread(k + 1, 2);
  const Eigen::Vector3d axis(std::cos(azimuth), std::sin(azimuth), 0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() =
      Eigen::Vector3d((Spread(k + 1, 3) - 0.5) * 0.3 * d, (Spread(k + 1, 5) - 0.5) * 0.2 * d, d);
  X.linear() = Eigen::AngleAxisd(c.tilt_rad, axis).toRotationMatrix() *
               FacingRotation(0, 0, (Spread(k + 1, 7) - 0.5) * M_PI);
  return X;
}

}  // namespace

ErrorStats Summarize(std::vector<double> values) {
  ErrorStats s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const auto rank = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
    return values[std::clamp<std::size_t>(i, 1, values.size()) - 1];
  };
  s.median = rank(0.5);
  s.p95 = rank(0.95);
  s.worst = values.back();
  return s;
}

CameraMismatch SweepMismatch() {
  CameraMismatch m;
  m.focal_error = 0.01;
  m.cx_error_px = 2;
  m.cy_error_px = -2;
  m.k1_error = 0.01;
  return m;
}

MarkerConditionResult RunMarkerCondition(const VisionCondition& c) {
  CameraSimParams params = SweepCamera(c.mismatch);
  ValidateParams(params);
  CameraSimModel model(params);
  MarkerPoseParams marker;
  marker.marker_ids = "0";
  marker.marker_size_m = kMarkerSizeM;
  marker.tracking = false;  // every frame an independent pose
  ValidateParams(marker);
  MarkerPoseStage stage(marker);
  StageHarness harness(stage, 4);
  harness.Watch<MarkerPose>("poses");
  auto pool = ImagePool::Create(ImageFormat{params.width_px, params.height_px, 1}, 2);
  MarkerConditionResult r;
  std::vector<double> t_err, range_err, r_err;
  for (int k = 0; k < c.frames; ++k) {
    CameraFrame frame;
    frame.index = k;
    frame.intrinsics = model.camera(0);  // the calibration, not the camera that renders
    frame.image = pool->Acquire();
    cv::Mat image = frame.image.MutableView();
    CameraTruth truth;
    const CameraSimModel::ScenePoses poses =
        model.PosesWith(ObjectPose(c, k), Eigen::Isometry3d::Identity(), 0);
    model.Render(0, poses, 0, k, image, truth);
    ++r.frames;
    harness.SetTimeNs(k * 33'000'000LL);
    harness.Feed("frames", frame);
    harness.Process();
    const auto out = harness.Drain<MarkerPose>("poses");
    if (out.empty() || !out[0].payload.valid || out[0].payload.marker_count < 1) continue;
    ++r.detected;
    const Eigen::Isometry3d est = out[0].payload.markers[0].X_CM.ToIsometry();
    const Eigen::Isometry3d real = truth.markers[0].X_CM.ToIsometry();
    t_err.push_back(100 * (est.translation() - real.translation()).norm() / c.distance_m);
    range_err.push_back(100 * (est.translation().norm() - real.translation().norm()) /
                        c.distance_m);
    r_err.push_back(Eigen::AngleAxisd(real.linear().transpose() * est.linear()).angle() * 180 /
                    M_PI);
  }
  r.translation_percent = Summarize(t_err);
  r.range_percent = Summarize(range_err);
  r.rotation_deg = Summarize(r_err);
  return r;
}

SsdConditionResult RunSsdCondition(const VisionCondition& c) {
  CameraSimParams params = SweepCamera(c.mismatch);
  params.marker_x_m = 100;  // out of sight: the patch alone
  params.patches[0].name = "patch";
  params.patches[0].texels = 32;
  params.patches[0].size_m = kPatchSizeM;
  params.patches[0].trajectory = TrajectoryParams{};  // at the object's origin
  params.rate_hz = 30;
  ValidateParams(params);
  CameraSimModel model(params);
  const double d = c.distance_m;
  const auto pose_at = [&](int k) {
    const double s = std::sin(2 * M_PI * k / 30.0);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(0.1 * d + 0.03 * d * s, -0.05 * d, d);
    X.linear() = Eigen::AngleAxisd(c.tilt_rad + 0.1 * s, Eigen::Vector3d::UnitX()) *
                 FacingRotation(0, 0, 0.1 * s);
    return model.PosesWith(X, Eigen::Isometry3d::Identity(), k / params.rate_hz);
  };
  cv::Mat image;
  CameraTruth truth0;
  model.Render(0, pose_at(0), 0, 0, image, truth0);
  const Eigen::Vector2d c0 = truth0.patches[0].center_px;
  // The largest square inside the patch's image (its short side is foreshortened by
  // cos θ), a little inside its edges, within [kMinTemplatePx, kMaxTemplatePx].
  const double short_side_px =
      params.focal_length_px * kPatchSizeM / d * std::cos(c.tilt_rad + 0.1);
  const int side =
      std::clamp(static_cast<int>(0.8 * short_side_px), kMinTemplatePx, kMaxTemplatePx);
  const Eigen::Matrix3d H0_inverse = truth0.patches[0].H_from_first.inverse();
  const cv::Rect box(static_cast<int>(std::lround(c0.x())) - side / 2,
                     static_cast<int>(std::lround(c0.y())) - side / 2, side, side);
  const Eigen::Vector2d p0(box.x + 0.5 * (side - 1), box.y + 0.5 * (side - 1));
  ssd::SsdOptions options;
  options.warp = WarpKind::kHomography;
  ssd::SsdPatchTracker tracker(options);
  tracker.Init(image, box);
  SsdConditionResult r;
  r.template_px = side;
  std::vector<double> errors;
  for (int k = 1; k <= c.frames; ++k) {
    CameraTruth truth;
    model.Render(0, pose_at(k), k / params.rate_hz, k, image, truth);
    const ssd::SsdPatchResult& t = tracker.Track(image);
    ++r.frames;
    r.converged += t.converged;
    // H_from_first maps from the model's own frame 0 (its scripted pose at t = 0), so
    // from this sequence's first frame it is H_k · H_0⁻¹.
    const Eigen::Matrix3d H = truth.patches[0].H_from_first * H0_inverse;
    errors.push_back((t.center_px - ssd::ApplyWarp(H, p0)).norm());
  }
  r.error_px = Summarize(errors);
  return r;
}

}  // namespace vtp::testing
