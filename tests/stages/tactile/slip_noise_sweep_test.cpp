// ShearSlip's noise-scaled slip test (slip_noise_k, SlipSignificance, with ContactFeatures'
// centroid_above_break) against the paper's dr rule on the sweep's slip trials
// (tests/testing/tactile_sweep.h), one sensor (seed 1): slides at 2, 5, 10 and 50 mm/s with step
// and ramp onsets and a 10 s hold, on the oracle-calibrated default sensor and on the lab preset's
// mismatched sensor calibrated with the crosstalk kernel. The figures are docs/accuracy.md's;
// bounds within 2×.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "tests/testing/tactile_sweep.h"

namespace vtp::sweep {
namespace {

constexpr double kNoiseK = 7;

/// The paper's dr rule with the pressure centroid (noise_k 0), or the noise-scaled test
/// with the centroid above the break threshold (the pair docs/accuracy.md recommends).
Grid SlipGrid(double noise_k) {
  Grid g;
  g.slip_speeds_m_s = {0.002, 0.005, 0.01, 0.05};
  g.hold_s = 10;
  g.slip_noise_k = noise_k;
  g.centroid_above_break = noise_k > 0;
  return g;
}

void Print(const char* name, const Samples& s) {
  std::printf(
      "[ measured ] %-22s recall %d/%d (below 5 mm/s %d/%d), precision %d/%d, hold false "
      "slips %d in %.0f s; 5 mm/s step %.2f ms, 10 mm/s step %.2f ms, 50 mm/s ramp %.2f ms\n",
      name, s.recalled, s.true_slips, s.slow_recalled, s.slow_true_slips, s.correct, s.reported,
      s.hold_false_slips, s.hold_s, s.LatencyMs(10), s.LatencyMs(20), s.LatencyMs(31));
}

struct DrAndNoise {
  Samples dr, noise;
};

DrAndNoise Measure(const Condition& c) {
  const WorkDirectory dir("vtp_slip_noise_sweep");
  const CalibrationData cal = Calibrate(c, 1, dir.path());
  return {MeasureSlip(c, cal, 1, SlipGrid(0)), MeasureSlip(c, cal, 1, SlipGrid(kNoiseK))};
}

TEST(SlipNoiseSweep, TheNoiseScaledTestFindsTheSlowSlipsTheDrRuleMisses) {
  const DrAndNoise oracle = Measure(StandardConditions()[0]);
  Print("oracle, dr", oracle.dr);
  Print("oracle, noise k 7", oracle.noise);
  // The dr rule (7.6 mm/s at 1.9 kHz) finds the 10 and 50 mm/s slides only.
  EXPECT_EQ(oracle.dr.recalled, 4);
  // The noise-scaled test finds every slide, 2 mm/s included, and nothing in the hold.
  EXPECT_EQ(oracle.noise.recalled, oracle.noise.true_slips);
  EXPECT_EQ(oracle.noise.correct, oracle.noise.reported);
  EXPECT_EQ(oracle.noise.hold_false_slips, 0);
  // 5 mm/s steps within 5 ms (docs/accuracy.md: 4.83–4.95 ms over 3 sensors).
  EXPECT_LE(oracle.noise.LatencyMs(10), 5.0);
  EXPECT_LT(oracle.noise.LatencyMs(20), oracle.dr.LatencyMs(20));
}

TEST(SlipNoiseSweep, OnTheMismatchedSensorCalibratedWithTheKernel) {
  const DrAndNoise lab = Measure(KernelConditions()[0]);
  Print("mismatch+kernel, dr", lab.dr);
  Print("mismatch+kernel, noise 7", lab.noise);
  EXPECT_EQ(lab.noise.recalled, lab.noise.true_slips);
  EXPECT_GT(lab.noise.recalled, lab.dr.recalled);
  EXPECT_EQ(lab.noise.correct, lab.noise.reported);
  EXPECT_EQ(lab.noise.hold_false_slips, 0);
  // The drift and hysteresis slow the 5 mm/s step (measured 6.93 ms; the dr rule 71 ms).
  EXPECT_LE(lab.noise.LatencyMs(10), 2 * 6.93);
}

}  // namespace
}  // namespace vtp::sweep
