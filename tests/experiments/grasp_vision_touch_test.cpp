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
  double phi_at_two_finger_rad = 0;
};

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
  return o;
}

TEST(SeedGraspVisionTouch, VisionThenTouchReachesTheGraspForceWithLittleDisturbance) {
  const GraspOutcome tactile =
      Summarize(RunExperiment("graphs/seed_grasp_vision_touch.yaml", 20, {},
                              {{"plant.truth", "truth"}, {"supervisor.phase_events", "phases"}}));
  ASSERT_TRUE(tactile.failure.empty()) << tactile.failure;
  const GraspOutcome baseline = Summarize(RunBaseline());
  ASSERT_TRUE(baseline.failure.empty()) << baseline.failure;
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
}

}  // namespace
}  // namespace vtp
