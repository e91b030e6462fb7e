// graphs/seed_visuotactile_manipulation.yaml, the visuo-tactile framework paper's
// experiment: approach, contact, slide to the desired contact point (< 1 mm), lift,
// translate the object 10 cm along x, y and z in turn, rotate it about z and y; after
// each new target the position error falls below 1 mm within 2 s while the contact
// force stays within ±30 % of its set point. With the two arrays' force gains
// mis-calibrated by −30 % and +30 % the object does not drift (< 2 mm over 10 s).

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "tests/experiments/experiment_run.h"

namespace vtp {
namespace {

using testing::ExperimentRun;
using testing::RunExperiment;

constexpr double kForceN = 1.0;
constexpr double kTargetEveryS = 3.0;
// The graph's target_schedule: (dx, dy, dz, rx, ry, rz), one every 3 s from manipulate.
const std::array<std::array<double, 6>, 6> kTargets = {{{0, 0, 0.02, 0, 0, 0},
                                                        {0.1, 0, 0.02, 0, 0, 0},
                                                        {0.1, 0.1, 0.02, 0, 0, 0},
                                                        {0.1, 0.1, 0.12, 0, 0, 0},
                                                        {0.1, 0.1, 0.12, 0, 0, 0.5236},
                                                        {0.1, 0.1, 0.12, 0, 0.3491, 0.5236}}};

struct ManipulationOutcome {
  std::string failure;
  bool reached_manipulate = false;
  double contact_error_mm =
      1e9;  ///< left contact vs its desired point in O along the surface, at lift
  std::vector<double> settle_s;  ///< per target: last time the error was >= 1 mm, after it
  double min_force_n = 1e9, max_force_n = 0;  ///< during manipulation (truth)
  double drift_mm = 1e9;                      ///< object displacement over the last 10 s (holding)
};

ManipulationOutcome RunManipulation(const std::map<std::string, std::string>& overrides) {
  ManipulationOutcome o;
  const ExperimentRun run =
      RunExperiment("graphs/seed_visuotactile_manipulation.yaml", 40, overrides,
                    {{"plant.truth", "truth"}, {"supervisor.phase_events", "phases"}});
  o.failure = run.failure;
  if (!o.failure.empty() || run.probe == nullptr) return o;
  const auto& probe = *run.probe;
  double t0 = -1;
  for (const PhaseEvent& e : probe.phase_events) {
    if (e.to == FusionPhase::kManipulate) t0 = 1e-9 * static_cast<double>(e.time_ns);
  }
  o.reached_manipulate = t0 > 0;
  if (!o.reached_manipulate) return o;
  Eigen::Isometry3d X_WO_start = Eigen::Isometry3d::Identity();
  for (const PlantTruth& t : probe.truths) {
    if (t.time_s < t0) continue;
    X_WO_start = t.X_WO.ToIsometry();
    // Along the surface: the pad's compliance puts the contact centre F/k = 1 mm inside
    // the surface (the normal offset), which sliding cannot and should not change.
    const Eigen::Vector3d p_O = X_WO_start.inverse() * t.contacts[0].position_W;
    Eigen::Vector3d e = p_O - Eigen::Vector3d(0, 0.02, 0.01);
    e.y() = 0;  // the surface normal at the desired point is +y_O
    o.contact_error_mm = 1e3 * e.norm();
    break;
  }
  o.settle_s.assign(kTargets.size(), 0);
  Eigen::Vector3d p_hold = Eigen::Vector3d::Zero();
  bool holding = false;
  const double t_end = probe.truths.back().time_s;
  double drift_m = 0;
  for (const PlantTruth& t : probe.truths) {
    const double since = t.time_s - t0;
    if (since < 0) continue;
    const auto k =
        std::min<std::size_t>(kTargets.size() - 1, static_cast<std::size_t>(since / kTargetEveryS));
    const Eigen::Vector3d target =
        X_WO_start.translation() + Eigen::Vector3d(kTargets[k][0], kTargets[k][1], kTargets[k][2]);
    const Eigen::Vector3d r(kTargets[k][3], kTargets[k][4], kTargets[k][5]);
    Eigen::Matrix3d R_target = X_WO_start.linear();
    if (r.norm() > 0) R_target = Eigen::AngleAxisd(r.norm(), r.normalized()) * R_target;
    const double error = (t.X_WO.translation_m - target).norm();
    const double angle =
        Eigen::AngleAxisd(R_target.transpose() * t.X_WO.rotation.toRotationMatrix()).angle();
    // Settled: within 1 mm and 1°.
    if (error >= 1e-3 || angle >= M_PI / 180) {
      o.settle_s[k] = since - static_cast<double>(k) * kTargetEveryS;
    }
    for (const auto& c : t.contacts) {
      o.min_force_n = std::min(o.min_force_n, c.normal_force_n);
      o.max_force_n = std::max(o.max_force_n, c.normal_force_n);
    }
    if (t.time_s >= t_end - 10) {
      if (!holding) p_hold = t.X_WO.translation_m;
      holding = true;
      drift_m = std::max(drift_m, (t.X_WO.translation_m - p_hold).norm());
    }
  }
  o.drift_mm = 1e3 * drift_m;
  return o;
}

void Print(const char* label, const ManipulationOutcome& o) {
  std::printf("%s: contact error at lift %.3f mm; settle (< 1 mm, 1 deg) per target:", label,
              o.contact_error_mm);
  for (double s : o.settle_s) std::printf(" %.2f", s);
  std::printf(" s; force %.3f..%.3f N; drift over the last 10 s %.3f mm\n", o.min_force_n,
              o.max_force_n, o.drift_mm);
}

TEST(SeedVisuotactileManipulation, EachTargetWithin1mmIn2sWithTheForceHeld) {
  const ManipulationOutcome o = RunManipulation({});
  ASSERT_TRUE(o.failure.empty()) << o.failure;
  ASSERT_TRUE(o.reached_manipulate);
  Print("calibrated", o);
  // The criteria (contact < 1 mm, settle <= 2 s, force +-30 %, drift < 2 mm) with bounds
  // 2x the published figures (docs/experiments.md): contact 0.220 mm; settle 1.02..1.87 s;
  // force 0.988..1.050 N; drift 0.089 mm.
  EXPECT_LT(o.contact_error_mm, 0.44);
  for (std::size_t k = 0; k < o.settle_s.size(); ++k) EXPECT_LE(o.settle_s[k], 2.0) << k;
  EXPECT_GE(o.min_force_n, 0.976 * kForceN);
  EXPECT_LE(o.max_force_n, 1.1 * kForceN);
  EXPECT_LT(o.drift_mm, 0.178);
}

// One run is one path of the loop. Three camera seeds that failed the criteria while the
// camera rendered 2 x 2 samples per pixel (3: no target settled; 4: the object drifted
// 36 mm; 8: the grasp never reached manipulate), each held to the criteria and to 2x
// the worst of 20 seeds (docs/experiments.md: contact 0.805 mm, force 0.970..1.173 N,
// drift 0.226 mm).
TEST(SeedVisuotactileManipulation, CameraSeedsThatOnceFailedMeetTheCriteria) {
  for (const int seed : {3, 4, 8}) {
    SCOPED_TRACE("camera.seed " + std::to_string(seed));
    const ManipulationOutcome o = RunManipulation({{"camera.seed", std::to_string(seed)}});
    ASSERT_TRUE(o.failure.empty()) << o.failure;
    ASSERT_TRUE(o.reached_manipulate);
    Print("camera seed", o);
    EXPECT_LT(o.contact_error_mm, 1.0);
    for (std::size_t k = 0; k < o.settle_s.size(); ++k) EXPECT_LE(o.settle_s[k], 2.0) << k;
    EXPECT_GE(o.min_force_n, 0.94 * kForceN);
    EXPECT_LE(o.max_force_n, 1.3 * kForceN);
    EXPECT_LT(o.drift_mm, 0.45);
  }
}

TEST(SeedVisuotactileManipulation, NoDriftWithForceGainsMiscalibratedByMinusAndPlus30Percent) {
  const ManipulationOutcome o = RunManipulation(
      {{"left_calib.gain_pa_per_count", "7"}, {"right_calib.gain_pa_per_count", "13"}});
  ASSERT_TRUE(o.failure.empty()) << o.failure;
  ASSERT_TRUE(o.reached_manipulate);
  Print("mis-calibrated -30 % / +30 %", o);
  // Published: drift 0.052 mm, targets in <= 1.85 s, force 0.919..1.180 N (bounds 2x of
  // the drift and of the force's deviation from 1 N, within the +-30 % criterion).
  for (std::size_t k = 0; k < o.settle_s.size(); ++k) EXPECT_LE(o.settle_s[k], 2.0) << k;
  EXPECT_GE(o.min_force_n, 0.838 * kForceN);
  EXPECT_LE(o.max_force_n, 1.3 * kForceN);
  EXPECT_LT(o.drift_mm, 0.104);
}

}  // namespace
}  // namespace vtp
