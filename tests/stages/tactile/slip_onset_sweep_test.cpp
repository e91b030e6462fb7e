// ShearSlip's onset-aware slip test (slip_noise_test onset, FitOnset) against the
// free-intercept windows (slip_noise_test windows) on the sweep's slip trials
// (tests/testing/tactile_sweep.h), both with ContactFeatures' centroid_above_make, on one
// lab-preset mismatched sensor calibrated with the crosstalk kernel (mismatch+kernel):
// slides at 2, 5, 10 and 50 mm/s with step and ramp onsets and a 10 s hold, and the 60 s
// hold at the placement that raised false slips before centroid_above_make (sensor 7,
// placement 2). The figures are docs/accuracy.md's; bounds within 2×.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "tests/testing/tactile_sweep.h"

namespace vtp::sweep {
namespace {

constexpr double kWindowsK = 7;  // docs/accuracy.md's windows setting
constexpr double kOnsetK = 7;    // the onset test's: the holds need 6.63 (docs/accuracy.md)
constexpr std::int64_t kSensor = 1;

Grid SlipGrid(const std::string& test) {
  Grid g;
  g.slip_speeds_m_s = {0.002, 0.005, 0.01, 0.05};
  g.hold_s = 10;
  g.slip_noise_k = test == "onset" ? kOnsetK : kWindowsK;
  g.slip_noise_test = test;
  g.centroid_above_make = true;
  return g;
}

void Print(const char* name, const Samples& s) {
  std::printf(
      "[ measured ] %-9s recall %d/%d, precision %d/%d, hold false slips %d in %.0f s (peak "
      "measure %.3f); 5 mm/s step %.2f ms, 10 mm/s step %.2f ms, 50 mm/s step %.2f ms, 2 mm/s "
      "step %.2f ms\n",
      name, s.recalled, s.true_slips, s.correct, s.reported, s.hold_false_slips, s.hold_s,
      s.hold_peak_measure, s.LatencyMs(10), s.LatencyMs(20), s.LatencyMs(30), s.LatencyMs(0));
}

class SlipOnsetSweep : public ::testing::Test {
 protected:
  WorkDirectory dir_{"vtp_slip_onset_sweep"};
};

TEST_F(SlipOnsetSweep, OnTheMismatchedSensorTheOnsetTestFindsTheStepSooner) {
  const Condition c = KernelConditions()[0];  // mismatch+kernel
  const CalibrationData cal = Calibrate(c, kSensor, dir_.path());
  const Samples windows = MeasureSlip(c, cal, kSensor, SlipGrid("windows"));
  const Samples onset = MeasureSlip(c, cal, kSensor, SlipGrid("onset"));
  Print("windows", windows);
  Print("onset", onset);
  EXPECT_EQ(onset.recalled, onset.true_slips);
  EXPECT_EQ(onset.correct, onset.reported);
  EXPECT_EQ(onset.hold_false_slips, 0);
  // The 5 mm/s step (measured: onset 5.35 ms, windows 5.88 ms: sensor 1 is the sweep's
  // worst for both).
  EXPECT_LE(onset.LatencyMs(10), 2 * 5.35);
  EXPECT_LT(onset.LatencyMs(10), windows.LatencyMs(10));
  EXPECT_LE(onset.LatencyMs(20), windows.LatencyMs(20));
}

TEST_F(SlipOnsetSweep, TheHoldThatOnceRaisedFalseSlipsRaisesNone) {
  const Condition c = KernelConditions()[0];
  const CalibrationData cal = Calibrate(c, 7, dir_.path());
  Grid g = SlipGrid("onset");
  g.slip_trials = false;
  g.hold_s = 60;
  g.hold_first_placement = 2;
  g.hold_placements = 3;
  const Samples s = MeasureSlip(c, cal, 7, g);
  std::printf(
      "[ measured ] sensor 7 placement 2, onset k %.1f: %d false slips in %.0f s, peak "
      "measure %.3f\n",
      kOnsetK, s.hold_false_slips, s.hold_s, s.hold_peak_measure);
  EXPECT_EQ(s.hold_s, 60);
  EXPECT_EQ(s.hold_false_slips, 0);
  // Measured 0.948 (kinks from 1 moving frame: 3 false slips there even at k 9).
  EXPECT_LT(s.hold_peak_measure, 1);
  EXPECT_GT(s.hold_peak_measure, 0.3);  // the statistic ran: not a hold it never judged
}

}  // namespace
}  // namespace vtp::sweep
