// graphs/seed_grasp_vision_touch.yaml, the grasping paper's experiment: vision approach,
// switch to touch below 0.5 mm/s, make contact, reorient until |φ| < 1°, two-finger
// contact, grasp force to F_des within 5 %; and the disturbance it puts on the object
// (the mount's F/T sensor) against the paper's wrist-force compliance baseline.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "tests/experiments/experiment_run.h"

namespace vtp {
namespace {

using testing::ExperimentRun;
using testing::PhasesEntered;
using testing::RunExperiment;

constexpr double kDesiredForceN = 1.0;

double PhaseTime(const testing::ExperimentProbe& p, FusionPhase phase) {
  for (const PhaseEvent& e : p.phase_events) {
    if (e.to == phase) return 1e-9 * static_cast<double>(e.time_ns);
  }
  return -1;
}

double PeakDisturbanceN(const testing::ExperimentProbe& p, double until_s) {
  double peak = 0;
  for (const PlantTruth& t : p.truths) {
    if (t.time_s <= until_s) peak = std::max(peak, t.ft_force_n.norm());
  }
  return peak;
}

// The same scene under the paper's wrist-force compliance baseline ("servo float"):
// ServoFloatGrasp in place of the supervisor, after the same visual approach.
testing::ExperimentRun RunBaseline() {
  return RunExperiment("graphs/seed_grasp_vision_touch.yaml", 20, {},
                       {{"plant.truth", "truth"}, {"baseline.grasp", "command"}},
                       [](YAML::Node& root) {
                         testing::RemoveStage(root, "supervisor");
                         YAML::Node b;
                         b["kind"] = "ServoFloatGrasp";
                         b["group"] = "loop";
                         b["params"]["desired_force_n"] = kDesiredForceN;
                         root["stages"]["baseline"] = b;
                         testing::Connect(root, "plant.truth", "baseline.truth");
                         testing::Connect(root, "servo.status", "baseline.servo", 8, "drop_oldest");
                         testing::Connect(root, "baseline.grasp", "plant.grasp", 8, "drop_oldest");
                         testing::Connect(root, "baseline.state", "fusion.state", 8, "drop_oldest");
                       });
}

struct GraspOutcome {
  std::string failure;
  std::vector<FusionPhase> phases;
  std::array<double, 2> final_force_n{};
  double peak_disturbance_n = 0;
  double maintain_s = -1;
  double phi_at_reorient_rad = 0;    ///< truth: the left contact's φ entering reorient
  double phi_at_two_finger_rad = 0;  ///< ... and entering two-finger contact
  double converged_s = -1;           ///< image error below 1 px from here to the end of approach
  double converged_error_px = 0;
  double converged_miss_m = -1;  ///< truth: tool point to the tube-end patch's centre, then
  double converged_flag_s = -1;  ///< ServoStatus.converged first set (speed < 0.5 mm/s, 0.1 s)
  double touch_s = -1;           ///< the supervisor left approach (make contact)
  double touch_miss_m = -1;      ///< truth: tool point to the patch's centre, then
};

// The tube-end patch's centre in O (graphs/seed_grasp_vision_touch.yaml patch_1_*); the
// robot point is the fingertip patches' midpoint, the tool origin (patch_2/3 at ±25 mm y_T).
const Eigen::Vector3d kTargetPatchInO(0.004, -0.01, 0.05);

/// When the image servo's error went below 1 px for good (until the supervisor left
/// approach), and how far the tool then was from the target in the plant's truth.
/// The left contact's angle φ round the cylindrical fingertip in the plant's truth: its
/// arc position from the array's centre over ρ (graph: 8 columns of 5 mm, ρ = 20 mm).
double TrueLeftPhiRad(const testing::ExperimentProbe& p, double at_s) {
  constexpr double kCentreXM = 0.5 * (8 - 1) * 0.005, kFingertipRadiusM = 0.02;
  for (const PlantTruth& t : p.truths) {
    if (at_s < 0 || t.time_s + 1e-9 < at_s) continue;
    if (!t.contacts[0].in_contact) return std::nan("");
    return (t.contacts[0].x_m - kCentreXM) / kFingertipRadiusM;
  }
  return std::nan("");
}

double MissM(const testing::ExperimentProbe& p, double at_s) {
  for (const PlantTruth& t : p.truths) {
    if (t.time_s + 1e-9 < at_s) continue;
    const Eigen::Vector3d target = t.X_WO.rotation * kTargetPatchInO + t.X_WO.translation_m;
    return (t.X_WT.translation_m - target).norm();
  }
  return -1;
}

void ImageServoConvergence(const testing::ExperimentProbe& p, GraspOutcome& o) {
  const double touch_s = PhaseTime(p, FusionPhase::kMakeContact);
  o.touch_s = touch_s;
  if (touch_s > 0) o.touch_miss_m = MissM(p, touch_s);
  for (std::size_t k = 0; k < p.servo_statuses.size(); ++k) {
    const double t = p.servo_times_s[k];
    const ServoStatus& s = p.servo_statuses[k];
    if (s.converged && o.converged_flag_s < 0) o.converged_flag_s = t;
    if (touch_s > 0 && t >= touch_s) break;
    const bool below = s.valid && s.error_norm_px < 1.0;
    if (!below) o.converged_s = -1;
    if (below && o.converged_s < 0) {
      o.converged_s = t;
      o.converged_error_px = s.error_norm_px;
    }
  }
  if (o.converged_s >= 0) o.converged_miss_m = MissM(p, o.converged_s);
}

/// Runs, keeps the figures, and lets the graph (and its DDS topics) go.
GraspOutcome Summarize(const ExperimentRun& run) {
  GraspOutcome o;
  o.failure = run.failure;
  if (run.probe == nullptr || run.probe->truths.empty()) {
    if (o.failure.empty()) o.failure = "no plant truth";
    return o;
  }
  const auto& probe = *run.probe;
  o.phases = PhasesEntered(probe);
  const PlantTruth& end = probe.truths.back();
  o.final_force_n = {end.contacts[0].normal_force_n, end.contacts[1].normal_force_n};
  o.peak_disturbance_n = PeakDisturbanceN(probe, 1e9);
  o.maintain_s = PhaseTime(probe, FusionPhase::kMaintain);
  o.phi_at_reorient_rad = TrueLeftPhiRad(probe, PhaseTime(probe, FusionPhase::kReorient));
  o.phi_at_two_finger_rad = TrueLeftPhiRad(probe, PhaseTime(probe, FusionPhase::kTwoFingerContact));
  ImageServoConvergence(probe, o);
  return o;
}

TEST(SeedGraspVisionTouch, VisionThenTouchReachesTheGraspForceWithLittleDisturbance) {
  const GraspOutcome tactile =
      Summarize(RunExperiment("graphs/seed_grasp_vision_touch.yaml", 20, {},
                              {{"plant.truth", "truth"},
                               {"supervisor.phase_events", "phases"},
                               {"servo.status", "servo"}}));
  ASSERT_TRUE(tactile.failure.empty()) << tactile.failure;
  const GraspOutcome baseline = Summarize(RunBaseline());
  ASSERT_TRUE(baseline.failure.empty()) << baseline.failure;
  std::printf(
      "image servo: error below 1 px from %.2f s (%.3f px), tool %.2f mm from the target "
      "patch (truth); converged (speed < 0.5 mm/s for 0.1 s) at %.2f s; touch phase from "
      "%.2f s, tool %.2f mm from the target patch (truth)\n",
      tactile.converged_s, tactile.converged_error_px, 1e3 * tactile.converged_miss_m,
      tactile.converged_flag_s, tactile.touch_s, 1e3 * tactile.touch_miss_m);
  std::printf(
      "reorient (truth): the left contact at phi %.3f deg entering reorient, %.3f deg entering "
      "two-finger contact\n",
      tactile.phi_at_reorient_rad * 180 / M_PI, tactile.phi_at_two_finger_rad * 180 / M_PI);
  std::printf(
      "tactile: maintain at %.2f s, forces %.3f / %.3f N, peak disturbance %.3f N; "
      "servo float: forces %.3f / %.3f N, peak disturbance %.3f N; ratio %.2f\n",
      tactile.maintain_s, tactile.final_force_n[0], tactile.final_force_n[1],
      tactile.peak_disturbance_n, baseline.final_force_n[0], baseline.final_force_n[1],
      baseline.peak_disturbance_n, tactile.peak_disturbance_n / baseline.peak_disturbance_n);
  const std::vector<FusionPhase> expected = {
      FusionPhase::kApproach,         FusionPhase::kMakeContact, FusionPhase::kReorient,
      FusionPhase::kTwoFingerContact, FusionPhase::kGraspForce,  FusionPhase::kMaintain};
  EXPECT_EQ(tactile.phases, expected);
  for (const double f : tactile.final_force_n)
    EXPECT_NEAR(f, kDesiredForceN, 0.05 * kDesiredForceN);
  for (const double f : baseline.final_force_n)
    EXPECT_NEAR(f, kDesiredForceN, 0.1 * kDesiredForceN);
  EXPECT_LE(tactile.peak_disturbance_n, 0.5 * baseline.peak_disturbance_n);
  // The approach (docs/experiments.md: error < 1 px from 4.54 s, touch from 5.12 s with
  // the tool 0.99 mm from the target in the plant's truth). Bounds: +1 s on the times,
  // 2x on the miss.
  EXPECT_GT(tactile.converged_s, 0);
  EXPECT_LE(tactile.converged_s, 5.5);
  EXPECT_GT(tactile.converged_flag_s, 0);
  EXPECT_LE(tactile.touch_s, 6.1);
  EXPECT_GE(tactile.touch_s, tactile.converged_s);
  EXPECT_GT(tactile.touch_miss_m, 0);
  EXPECT_LE(tactile.touch_miss_m, 2e-3);
  EXPECT_NEAR(tactile.maintain_s, 16.55, 1.0);  // published: maintain at 16.55 s
  // Reorient until |φ| < 1°, judged on the truth: published −7.98° at the start (the
  // imprecise visual target), −0.164° when it hands over; bound 2x the latter.
  EXPECT_LT(tactile.phi_at_reorient_rad, -5 * M_PI / 180);
  EXPECT_LT(std::abs(tactile.phi_at_two_finger_rad), 0.33 * M_PI / 180);
}

}  // namespace
}  // namespace vtp
