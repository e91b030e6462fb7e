// The vision accuracy sweep, reduced (the full grid: bench/accuracy_sweep_vision.cpp):
// marker pose and SSD tracking against CameraSim's truth with a camera that renders
// through other intrinsics than the calibration the pipeline is given (focal +1 %,
// principal point (+2, -2) px, k1 + 0.01). And why the marker's 1 %-of-distance goal
// cannot hold with that camera: a focal error ε moves the range by ε·d whatever the
// estimator (the tag's image scales by 1 + ε, which is exactly the image of the tag at
// d / (1 + ε)): the calibration, not the pose estimator, bounds it.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/testing/vision_accuracy_sweep.h"

namespace vtp {
namespace {

using testing::MarkerConditionResult;
using testing::RunMarkerCondition;
using testing::RunSsdCondition;
using testing::SsdConditionResult;
using testing::SweepMismatch;
using testing::VisionCondition;

constexpr double kDeg = M_PI / 180;

void Print(const char* what, const VisionCondition& c, const MarkerConditionResult& r) {
  std::printf(
      "%s: d %.2f m, tilt %.0f deg: detected %d/%d; translation %% of d median %.3f p95 %.3f "
      "worst %.3f; range %% median %+.3f; rotation median %.2f deg\n",
      what, c.distance_m, c.tilt_rad / kDeg, r.detected, r.frames, r.translation_percent.median,
      r.translation_percent.p95, r.translation_percent.worst, r.range_percent.median,
      r.rotation_deg.median);
}

TEST(VisionAccuracySweep, MarkerWithTheMiscalibratedCameraIsBoundByItsFocalError) {
  for (const double d : {0.3, 1.2}) {
    for (const double tilt : {0.0, 60 * kDeg}) {
      const VisionCondition c{d, tilt, SweepMismatch(), 6};
      const MarkerConditionResult r = RunMarkerCondition(c);
      Print("mis-calibrated", c, r);
      EXPECT_EQ(r.detected, r.frames);
      // Measured (docs/accuracy.md): median 0.98..1.07 %, worst 1.20 %; range −1.03..−1.00 %.
      EXPECT_LE(r.translation_percent.median, 1.3);
      EXPECT_LE(r.translation_percent.worst, 2.0);
      // The tag looks 1 % larger: it is placed about 1 % of d too close.
      EXPECT_LT(r.range_percent.median, -0.7);
      EXPECT_GT(r.range_percent.median, -1.3);
    }
  }
}

TEST(VisionAccuracySweep, EachIntrinsicsErrorMovesThePoseByItsOwnFraction) {
  for (const double focal_error : {0.01, -0.01}) {
    CameraMismatch m;
    m.focal_error = focal_error;
    const VisionCondition c{0.6, 30 * kDeg, m, 6};
    const MarkerConditionResult r = RunMarkerCondition(c);
    Print(focal_error > 0 ? "focal +1 %" : "focal -1 %", c, r);
    EXPECT_EQ(r.detected, r.frames);
    // d / (1 + ε) − d = −ε/(1 + ε)·d: −0.990 % and +1.010 %.
    EXPECT_NEAR(r.range_percent.median, -100 * focal_error / (1 + focal_error), 0.15);
  }
  // The principal point 2 px off in x and y: the marker is placed sideways by
  // |Δc| / f = 2.83 / 900 of its distance (0.314 %), its range hardly moves.
  CameraMismatch centre;
  centre.cx_error_px = 2;
  centre.cy_error_px = -2;
  const VisionCondition shifted{0.6, 30 * kDeg, centre, 6};
  const MarkerConditionResult s = RunMarkerCondition(shifted);
  Print("principal point (+2, -2) px", shifted, s);
  EXPECT_NEAR(s.translation_percent.median, 100 * std::hypot(2.0, 2.0) / 900, 0.05);
  EXPECT_LT(std::abs(s.range_percent.median), 0.1);
  // The same scene with the calibration right: the estimator's own error is far below.
  const VisionCondition exact{0.6, 30 * kDeg, CameraMismatch{}, 6};
  const MarkerConditionResult r = RunMarkerCondition(exact);
  Print("calibrated", exact, r);
  EXPECT_EQ(r.detected, r.frames);
  EXPECT_LE(r.translation_percent.median, 0.016);  // measured 0.008 % (docs/accuracy.md)
}

void Print(const char* what, const VisionCondition& c, const SsdConditionResult& r) {
  std::printf(
      "ssd%s: d %.2f m, tilt %.0f deg, template %d px: converged %d/%d, error median "
      "%.3f p95 %.3f worst %.3f px\n",
      what, c.distance_m, c.tilt_rad / kDeg, r.template_px, r.converged, r.frames,
      r.error_px.median, r.error_px.p95, r.error_px.worst);
}

TEST(VisionAccuracySweep, SsdTrackingWithinATenthOfAPixelWithTheMiscalibratedCamera) {
  // The tracker works in pixels: the intrinsics' error does not reach it (the truth is
  // where the true camera put the patch).
  for (const double d : {0.3, 1.2}) {
    for (const double tilt : {0.0, 45 * kDeg}) {
      const VisionCondition c{d, tilt, SweepMismatch(), 10};
      const SsdConditionResult r = RunSsdCondition(c);
      Print("", c, r);
      EXPECT_EQ(r.converged, r.frames);
      EXPECT_GE(r.template_px, 18);
      EXPECT_LE(r.error_px.p95, 0.1);
    }
  }
}

TEST(VisionAccuracySweep, SsdBeyondATenthOfAPixelIsTheTemplatesSizeNotTheCalibration) {
  // At 70° (80° at the swing's end) the 60 mm patch is 14 px tall at 0.75 m: the
  // template is too small for 0.1 px, with or without the intrinsics' error.
  const VisionCondition mis{0.75, 70 * kDeg, SweepMismatch(), 10};
  VisionCondition exact = mis;
  exact.mismatch = CameraMismatch{};
  const SsdConditionResult a = RunSsdCondition(mis), b = RunSsdCondition(exact);
  Print(" mis-calibrated", mis, a);
  Print(" calibrated", exact, b);
  EXPECT_LE(a.template_px, 16);
  EXPECT_GT(a.error_px.p95, 0.1);
  EXPECT_GT(b.error_px.p95, 0.1);
  // Measured p95 0.217 px mis-calibrated, 0.127 px calibrated (the same 10 frames but for
  // where the true camera puts them): the small template, not the intrinsics, misses.
}

}  // namespace
}  // namespace vtp
