// SsdPatchTracker on CameraSim sequences with known motion: the tracked template centre
// against the simulator's truth (the frame-0 centre carried by the patch's exact
// image-plane homography H_from_first), RMS over every frame.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include <opencv2/core.hpp>

#include "stages/camera_sim/camera_sim_model.h"
#include "stages/ssd/ssd_patch_tracker.h"
#include "stages/ssd/ssd_warp.h"

namespace vtp::ssd {
namespace {

struct Outcome {
  double rms_px = 0;
  double max_px = 0;
  int converged = 0;
  int frames = 0;
  double travel_px = 0;  // how far the patch moved (that the test is not trivial)
};

Outcome Track(const CameraSimParams& p, const SsdOptions& options, int side, int frames) {
  CameraSimModel model(p);
  cv::Mat image;
  CameraTruth truth0;
  model.Render(0, model.PosesAt(0), 0, 0, image, truth0);
  EXPECT_TRUE(truth0.patches[0].visible);
  const Eigen::Vector2d c0 = truth0.patches[0].center_px;
  const cv::Rect box(static_cast<int>(std::lround(c0.x())) - side / 2,
                     static_cast<int>(std::lround(c0.y())) - side / 2, side, side);
  const Eigen::Vector2d p0(box.x + 0.5 * (side - 1), box.y + 0.5 * (side - 1));
  SsdPatchTracker tracker(options);
  tracker.Init(image, box);
  Outcome o;
  double sum_sq = 0;
  for (int k = 1; k < frames; ++k) {
    const double t = k / p.rate_hz;
    CameraTruth truth;
    model.Render(0, model.PosesAt(t), t, k, image, truth);
    const SsdPatchResult& r = tracker.Track(image);
    const Eigen::Vector2d expected = ApplyWarp(truth.patches[0].H_from_first, p0);
    const double e = (r.center_px - expected).norm();
    sum_sq += e * e;
    o.max_px = std::max(o.max_px, e);
    o.converged += r.converged;
    o.travel_px = std::max(o.travel_px, (expected - p0).norm());
    ++o.frames;
  }
  o.rms_px = std::sqrt(sum_sq / o.frames);
  return o;
}

CameraSimParams Scene() {
  CameraSimParams p;           // 640 × 480, f = 600 px, noise σ = 2 grey levels
  p.patches[0].size_m = 0.03;  // 36 px at 0.5 m
  p.patches[0].texels = 12;
  return p;
}

void Report(const char* what, const Outcome& o) {
  std::printf("%s: RMS %.3f px, max %.3f px, converged %d/%d, travel %.1f px\n", what, o.rms_px,
              o.max_px, o.converged, o.frames, o.travel_px);
}

TEST(SsdCameraSim, TranslationOfASinusoidalPatch) {
  CameraSimParams p = Scene();
  p.object.motion = "sinusoidal";
  p.object.amplitude_x_m = 0.03;
  p.object.amplitude_y_m = 0.015;
  p.object.period_s = 3;
  SsdOptions o;
  o.warp = WarpKind::kTranslation;
  const Outcome out = Track(p, o, 32, 90);
  Report("translation", out);
  EXPECT_GT(out.travel_px, 30);
  EXPECT_LE(out.rms_px, 0.026);  // measured 0.013 px: 2x (the goal: 0.1 px)
  EXPECT_EQ(out.converged, out.frames);
}

TEST(SsdCameraSim, SimilarityOfARotatingPatch) {
  CameraSimParams p = Scene();
  p.object.motion = "circular";
  p.object.radius_m = 0.015;
  p.object.period_s = 3;
  p.object.yaw_rate_rad_s = 0.35;  // 20° in the 3 s
  SsdOptions o;
  o.warp = WarpKind::kSimilarity;
  const Outcome out = Track(p, o, 32, 90);
  Report("similarity", out);
  EXPECT_GT(out.travel_px, 20);
  EXPECT_LE(out.rms_px, 0.03);  // measured 0.015 px: 2x (the goal: 0.1 px)
  EXPECT_EQ(out.converged, out.frames);
}

TEST(SsdCameraSim, AffineUnderIlluminationChangeWithNormalization) {
  CameraSimParams p = Scene();
  p.object.motion = "sinusoidal";
  p.object.amplitude_x_m = 0.02;
  p.object.amplitude_yaw_rad = 0.2;
  p.object.amplitude_z_m = 0.05;  // scale ±10 %
  p.object.period_s = 3;
  p.gain_amplitude = 0.3;
  p.offset_amplitude = 15;
  p.illumination_period_s = 2;
  SsdOptions o;
  o.warp = WarpKind::kAffine;
  o.normalize = true;
  const Outcome out = Track(p, o, 32, 90);
  Report("affine + normalization", out);
  EXPECT_LE(out.rms_px, 0.07);  // measured 0.035 px: 2x (the goal: 0.1 px)
  EXPECT_EQ(out.converged, out.frames);

  // Without normalization the same sequence is tracked worse or lost.
  o.normalize = false;
  const Outcome raw = Track(p, o, 32, 90);
  Report("affine, no normalization", raw);
  EXPECT_TRUE(raw.converged < raw.frames || raw.rms_px > out.rms_px);
}

TEST(SsdCameraSim, HomographyOfATiltingPatch) {
  CameraSimParams p = Scene();
  p.patches[0].size_m = 0.06;  // 72 px
  p.patches[0].texels = 16;
  p.object.motion = "sinusoidal";
  p.object.amplitude_x_m = 0.02;
  p.object.amplitude_pitch_rad = 0.35;
  p.object.period_s = 3;
  SsdOptions o;
  o.warp = WarpKind::kHomography;
  const Outcome out = Track(p, o, 64, 90);
  Report("homography", out);
  EXPECT_LE(out.rms_px, 0.024);  // measured 0.012 px: 2x (the goal: 0.1 px)
  EXPECT_EQ(out.converged, out.frames);
}

}  // namespace
}  // namespace vtp::ssd
