// graphs/prism_align.yaml: tactile reorientation of a flat pad onto a tapered prism's
// face (the grasping paper's reorient phase, |φ| < 1°, on a planar object), with the
// force held at its set point; without the rolling rows the pad stays at the taper.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <Eigen/Geometry>

#include "tests/experiments/experiment_run.h"

namespace vtp {
namespace {

constexpr double kTaperRad = 0.05;

struct Alignment {
  std::string failure;
  double angle_deg = 1e9;  ///< pad normal against the face's inward normal, at the end
  double force_n = 0;      ///< truth, at the end
  double touch_s = -1;     ///< first contact
  double aligned_s = -1;   ///< from when on the angle stayed below 1°
};

/// Pad normal against the +y_O face's inward normal. The face's outward normal is
/// (y_O + tan θ·z_O)/√(1 + tan²θ) in O; the left pad's normal toward the object is −y_T.
double PadFaceAngleDeg(const PlantTruth& t) {
  const Eigen::Vector3d n_face =
      (t.X_WO.rotation.toRotationMatrix() * Eigen::Vector3d(0, 1, std::tan(kTaperRad)))
          .normalized();
  const Eigen::Vector3d pad = -(t.X_WT.rotation.toRotationMatrix() * Eigen::Vector3d::UnitY());
  return std::acos(std::clamp(-pad.dot(n_face), -1.0, 1.0)) * 180 / M_PI;
}

Alignment RunAlign(const std::map<std::string, std::string>& overrides) {
  Alignment a;
  const testing::ExperimentRun run =
      testing::RunExperiment("graphs/prism_align.yaml", 8, overrides, {{"plant.truth", "truth"}});
  a.failure = run.failure;
  if (!a.failure.empty() || run.probe == nullptr || run.probe->truths.empty()) return a;
  for (const PlantTruth& t : run.probe->truths) {
    if (a.touch_s < 0 && t.contacts[0].in_contact) a.touch_s = t.time_s;
    const double angle_deg = PadFaceAngleDeg(t);
    if (angle_deg >= 1.0) a.aligned_s = -1;
    if (angle_deg < 1.0 && a.aligned_s < 0) a.aligned_s = t.time_s;
  }
  const PlantTruth& last = run.probe->truths.back();
  a.angle_deg = PadFaceAngleDeg(last);
  a.force_n = last.contacts[0].normal_force_n;
  return a;
}

TEST(PrismAlign, RollingRowsTurnThePadOntoTheTaperedFace) {
  const Alignment a = RunAlign({});
  ASSERT_TRUE(a.failure.empty()) << a.failure;
  std::printf(
      "prism align: touch at %.2f s, within 1 deg from %.2f s (%.2f s after touch); after 8 s "
      "pad vs face %.3f deg, force %.3f N\n",
      a.touch_s, a.aligned_s, a.aligned_s - a.touch_s, a.angle_deg, a.force_n);
  EXPECT_GT(a.touch_s, 0);
  EXPECT_GT(a.aligned_s, a.touch_s);
  // Bounds 2x the published figures (docs/experiments.md): within 1 deg 0.20 s after
  // touch, 0.223 deg after 8 s, force 1.025 N (set 1 N).
  EXPECT_LE(a.aligned_s - a.touch_s, 0.40);
  EXPECT_LT(a.angle_deg, 0.45);
  EXPECT_NEAR(a.force_n, 1.0, 0.05);
}

TEST(PrismAlign, WithoutTheRollingRowsThePadStaysAtTheTaper) {
  const Alignment a = RunAlign({{"tservo.projector_diagonal", "[0, 0, 1, 0, 0, 0]"},
                                {"fusion.p_tact_diagonal", "[0, 0, 1, 0, 0, 0]"}});
  ASSERT_TRUE(a.failure.empty()) << a.failure;
  std::printf("prism align, force only: pad vs face %.3f deg, force %.3f N\n", a.angle_deg,
              a.force_n);
  EXPECT_NEAR(a.angle_deg, kTaperRad * 180 / M_PI, 0.1);
  EXPECT_NEAR(a.force_n, 1.0, 0.05);
}

}  // namespace
}  // namespace vtp
