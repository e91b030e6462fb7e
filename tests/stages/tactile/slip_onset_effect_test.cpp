// Which of the lab preset's non-idealities bounds the onset test's worst 5 mm/s step
// (docs/accuracy.md, "The onset-aware test"): on mismatch+kernel sensor 1, the sweep's
// worst, the step crosses at 5.35 ms (frame 10 after the onset; the goal is <= 5 ms). The
// lab preset with effects switched off (tests/testing/tactile_sweep.h LabWithout,
// LabWithoutThese: the rest at the preset's values), each line calibrated with the
// crosstalk kernel as mismatch+kernel is, only the 5 mm/s step (the sweep's trial).
// Measured on sensor 1 (the statistic: ShearSlip's onset measure × k at 8, 9, 10 frames
// after the onset; the centroid's noise per frame over the 64 frames before it, from
// second differences; its gain: its slope over the first 10 frames along the slide,
// anchored at the stick level, over the true 5 mm/s):
//   the whole preset                     5.35 ms  5.38, 6.05, 8.29  noise 4.69 µm  gain 0.70
//   without the four history effects     5.35 ms  5.48, 6.28, 8.62        4.65 µm       0.71
//     (hysteresis, drift walk, drift settle, thermal)
//   without the four memoryless effects  4.30 ms  8.49 at frame 8         3.60 µm       0.83
//     (saturation shape, area spread, far coupling, scan ghost)
//   without saturation shape             4.83 ms  6.95, 8.34 (8, 9)       4.09 µm       0.76
//   without area spread                  4.83 ms  6.70, 7.47              4.29 µm       0.77
//   without far coupling                 4.83 ms  6.21, 7.29              4.21 µm       0.72
//   without scan ghost                   4.83 ms  6.50, 7.49              4.34 µm       0.74
//   the whole preset, true calibration   5.35 ms  4.28, 5.22, 7.31        5.38 µm       0.70
// (and with no effect, the default sensor: 4.30 ms, 8.11 at frame 8, 3.55 µm, 0.81). Each
// effect alone (LabWithOnly): 4.30 ms; pairs of the four memoryless: 4.30 ms but saturation
// shape + area spread 4.83 ms; any three: 4.83 ms. So no single effect nor pair is it:
// the four memoryless effects together lower the statistic to 0.65× (frame 8: 5.48 against
// 8.49) — their centroid noise 1.29× (3.60 -> 4.65 µm) and its first-10-frame slope 0.85×
// (0.71 against 0.83; the same raw noise through another calibration, ±0.1 a trial) — and
// the step crosses a frame later. The hysteresis (the hypothesis: unloading taxels lagging
// the centroid) is not it: without the history effects the same 5.35 ms, and over 64
// frames the centroid follows at 0.995 of the true speed with the whole preset. Over the
// 10 sensors (docs/accuracy.md, bench/accuracy_sweep --by-effect): the preset without the
// history effects has the same worst 5.35 ms, without the memoryless ones 4.30; without far
// coupling or scan ghost sensor 8 stays at 5.23 ms, so these hold on sensor 1, not every
// sensor. Bounds within 2× of these figures, latencies to the frame (0.53 ms).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "tests/testing/tactile_sweep.h"

namespace vtp::sweep {
namespace {

constexpr std::int64_t kSensor = 1;  // the sweep's worst 5 mm/s step on mismatch+kernel
constexpr int kStep5MmS = 10;        // Samples::slip_tag of the 5 mm/s step
constexpr double kGoalMs = 5;
constexpr double kFrameMs = 1e3 / 1900;
constexpr double kOnsetK = 7;

class SlipOnsetEffect : public ::testing::Test {
 protected:
  /// The 5 mm/s step on sensor 1 under `c` with the onset test (k 7, centroid above the
  /// make), its figures printed.
  Samples Step(const Condition& c) const {
    Grid g;
    g.slip_speeds_m_s = {0.002, 0.005};  // the 5 mm/s step's placement is the sweep's
    g.only_slip_tag = kStep5MmS;
    g.hold_s = 0;
    g.slip_noise_k = kOnsetK;
    g.slip_noise_test = "onset";
    g.centroid_above_make = true;
    const Samples s = MeasureSlip(c, Calibrate(c, kSensor, dir_.path()), kSensor, g);
    const SlipFollow& f = s.Follow(kStep5MmS);
    std::printf(
        "[ measured ] %-60s 5 mm/s step %.2f ms; statistic at 8, 9, 10 frames %.2f %.2f "
        "%.2f; gain over 10 / 64 frames %.3f / %.3f; noise %.2f um\n",
        c.name.c_str(), s.LatencyMs(kStep5MmS), kOnsetK * f.measure[8], kOnsetK * f.measure[9],
        kOnsetK * f.measure[10], f.gain_first, f.gain_long, 1e6 * f.noise_m);
    return s;
  }

  WorkDirectory dir_{"vtp_slip_onset_effect"};
};

TEST_F(SlipOnsetEffect, TheMismatchedStepsWorstLatencyIsBoundByTheFourMemorylessEffectsTogether) {
  const Samples lab = Step(KernelConditions()[0]);  // mismatch+kernel
  const Samples memoryless =
      Step(LabWithoutThese(HistoryEffectNames(), Calibration::kFittedKernel));
  const Samples history =
      Step(LabWithoutThese(MemorylessEffectNames(), Calibration::kFittedKernel));
  const double lab_ms = lab.LatencyMs(kStep5MmS);
  // The goal is not met with the lab preset (measured 5.35 ms): frame 9 after the onset
  // (4.83 ms) is below the limit (statistic 6.05 of 7), frame 10 above.
  EXPECT_GT(lab_ms, kGoalMs);
  EXPECT_LT(lab_ms, kGoalMs + 2 * kFrameMs);
  const SlipFollow& lab_follow = lab.Follow(kStep5MmS);
  EXPECT_LT(lab_follow.measure[9], 1);
  EXPECT_GT(lab_follow.measure[9], 0.5 * 6.05 / kOnsetK);
  // No steady lag (the hysteresis's would be): over 64 frames the centroid follows the
  // slide at 0.995 of the true speed.
  EXPECT_NEAR(lab_follow.gain_long, 1, 0.1);
  // Without the four history effects (the hysteresis among them): the same frame (5.35 ms).
  EXPECT_GT(memoryless.LatencyMs(kStep5MmS), kGoalMs);
  EXPECT_NEAR(memoryless.LatencyMs(kStep5MmS), lab_ms, 0.5 * kFrameMs);
  // Not the fit's: the same mismatched sensor with its true calibration (the oracle's,
  // which models none of the effects) crosses at the same frame (measured 5.35 ms).
  Condition oracle = KernelConditions()[0];
  oracle.name = "mismatch, true calibration";
  oracle.calibration = Calibration::kOracle;
  EXPECT_NEAR(Step(oracle).LatencyMs(kStep5MmS), lab_ms, 0.5 * kFrameMs);
  // Without the four memoryless effects: the default sensor's 4.30 ms, within the goal.
  EXPECT_LE(history.LatencyMs(kStep5MmS), kGoalMs);
  // What the memoryless effects do: the statistic at frame 8 0.65× (5.48 against 8.49),
  // the centroid's noise 1.29× (4.65 against 3.60 µm; the whole preset 4.69).
  const double lowered =
      memoryless.Follow(kStep5MmS).measure[8] / history.Follow(kStep5MmS).measure[8];
  EXPECT_LT(lowered, 1 - 0.5 * 0.35);
  EXPECT_GT(lowered, 1 - 2 * 0.35);
  const double raised = memoryless.Follow(kStep5MmS).noise_m / history.Follow(kStep5MmS).noise_m;
  EXPECT_GT(raised, 1 + 0.5 * 0.29);
  EXPECT_LT(raised, 1 + 2 * 0.29);
  EXPECT_GT(lab_follow.noise_m / history.Follow(kStep5MmS).noise_m, 1 + 0.5 * 0.29);
}

TEST_F(SlipOnsetEffect, WithoutAnyOneOfTheFourMemorylessEffectsTheStepIsWithinTheGoal) {
  for (const std::string& effect : MemorylessEffectNames()) {
    SCOPED_TRACE(effect);
    const Samples s = Step(LabWithout(effect, Calibration::kFittedKernel));
    // Measured 4.83 ms for each (frame 9; the whole preset's is frame 10).
    EXPECT_LE(s.LatencyMs(kStep5MmS), kGoalMs);
    EXPECT_GT(s.LatencyMs(kStep5MmS), kGoalMs - 2 * kFrameMs);
  }
}

}  // namespace
}  // namespace vtp::sweep
