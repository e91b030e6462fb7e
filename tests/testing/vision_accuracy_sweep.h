#pragma once
/// @file
/// The vision accuracy sweep (docs/accuracy_vision_experiments.md): CameraSim renders
/// through a camera that differs from the calibration the pipeline is given
/// (CameraSimParams::mismatch), and the errors are taken against CameraSim's truth.
///   - Marker: the MarkerPose stage (default parameters but tracking off: every frame is
///     an independent pose) on a 80 mm AprilTag 36h11 at distance d and tilt θ (the
///     marker normal's angle from the optical axis, about an in-plane axis that turns
///     from frame to frame), off the optical axis by up to 0.15·d, 1280×720, f = 900 px,
///     noise σ 2, 2×2 area samples. Error: |t̂ − t| / d of the marker's centre.
///   - SSD: SsdPatchTracker (homography warp, 3 levels) on a 60 mm random-texture patch
///     (32 texels, 1.9 mm) at d and θ (about x), off the axis by (0.1·d, −0.05·d), moving
///     sinusoidally (x ±0.03·d, tilt ±0.1 rad, yaw ±0.1 rad); the template the largest
///     square inside its image (0.8 × its short side, 8..48 px). Error: the tracked
///     centre against the truth's homography image of the first centre, px.
/// bench/accuracy_sweep_vision.cpp runs the full grid, tests/stages/vision/
/// vision_accuracy_sweep_test.cpp a reduced one.

#include <vector>

#include "stages/camera_sim/camera_sim_params.h"

namespace vtp::testing {

/// Median, 95th percentile (nearest rank) and worst of a sample.
struct ErrorStats {
  int count = 0;
  double median = 0, p95 = 0, worst = 0;
};
ErrorStats Summarize(std::vector<double> values);

/// The mis-calibrated camera of the sweep: the true focal length 1 % longer than the
/// calibration's, the principal point 2 px right and 2 px up of it, and a k1 residual
/// of 0.01 (2.5 px at the image corners of 1280×720, f = 900).
CameraMismatch SweepMismatch();

struct VisionCondition {
  double distance_m = 0.5;
  double tilt_rad = 0;
  CameraMismatch mismatch;
  int frames = 10;
};

struct MarkerConditionResult {
  int frames = 0;
  int detected = 0;
  ErrorStats translation_percent;  ///< |t̂ − t| / d, %, over the detected frames
  ErrorStats range_percent;        ///< (|t̂| − |t|) / d, % (signed: negative is closer)
  ErrorStats rotation_deg;
};
MarkerConditionResult RunMarkerCondition(const VisionCondition& condition);

struct SsdConditionResult {
  int frames = 0;       ///< frames tracked after the first
  int converged = 0;    ///< of them
  int template_px = 0;  ///< side of the tracked square
  ErrorStats error_px;
};
SsdConditionResult RunSsdCondition(const VisionCondition& condition);

}  // namespace vtp::testing
