// The tactile accuracy sweep (tests/testing/tactile_sweep.h) in a reduced form: one sensor
// (seed 1); spheres, lines and punches 4 and 15 mm across at 0.3 and 2 N, interior and
// edge, 5 frames each; slips at 10 and 50 mm/s with step and ramp onsets; a 60 s hold.
// Conditions: oracle (true calibration), fitted (`vtpipe calibrate`'s fit of a lab session
// on the default sensor), mismatch (the lab preset's non-idealities, fitted the same way)
// and mismatch+table (its response curve from the session's uniform loads), each of the
// last two also with the crosstalk fitted as a kernel (+kernel), and mismatch+monotone and
// mismatch+monotone+kernel (the fit's response a monotone curve). The figures
// are those docs/accuracy.md publishes for this reduced sweep; each bound is within 2× of
// its figure (bench/accuracy_sweep runs the full sweep). Where a goal is not met, a test
// shows what bounds it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "stages/sim/calibration_fit_sim.h"
#include "stages/sim/lab_calibration_session.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/calibration_fit.h"
#include "stages/tactile/calibration_response_table.h"
#include "tests/testing/tactile_sweep.h"

namespace vtp::sweep {
namespace {

Grid Reduced() {
  Grid g;
  g.sizes_m = {0.004, 0.015};
  g.forces_n = {0.3, 2};
  g.positions = 2;
  g.frames = 5;
  g.slip_speeds_m_s = {0.01, 0.05};
  g.hold_s = 0;
  return g;
}

/// The session CSVs and calibration files, removed when the test program ends.
const std::string& WorkDir() {
  static const WorkDirectory dir("vtp_accuracy_sweep_test");
  return dir.path();
}

/// The reduced sweep under `c` (memoised: each test reads what it needs).
const Samples& Sweep(const Condition& c, bool only_static = false) {
  static std::map<std::string, Samples> cache;
  const std::string key = c.name + "/" + std::to_string(static_cast<int>(c.calibration)) +
                          (only_static ? "/static" : "");
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const CalibrationData cal = Calibrate(c, 1, WorkDir());
  Samples s = MeasureStatic(c, cal, 1, Reduced());
  if (!only_static) s.Append(MeasureSlip(c, cal, 1, Reduced()));
  return cache.emplace(key, std::move(s)).first->second;
}

double P95(const std::vector<double>& v) { return Quantile(v, 0.95); }

void Print(const std::string& name, const Samples& s) {
  std::printf(
      "[ measured ] %-15s centroid p50 %.4f p95 %.4f max %.4f pitch | force p50 %.3f p95 %.3f "
      "max %.3f %% | orientation p50 %.3f p95 %.3f max %.3f deg | latency p95 %.2f max %.2f "
      "ms | recall %d/%d precision %d/%d\n",
      name.c_str(), Quantile(s.centroid_pitch, 0.5), P95(s.centroid_pitch),
      Quantile(s.centroid_pitch, 1), Quantile(s.force_percent, 0.5), P95(s.force_percent),
      Quantile(s.force_percent, 1), Quantile(s.orientation_deg, 0.5), P95(s.orientation_deg),
      Quantile(s.orientation_deg, 1), P95(s.latency_ms), Quantile(s.latency_ms, 1), s.recalled,
      s.true_slips, s.correct, s.reported);
}

/// Published figures of the reduced sweep (docs/accuracy.md), p95.
struct Figures {
  double centroid_pitch, force_percent, orientation_deg, latency_ms;
};

// Measured (p95 over the reduced sweep): centroid pitch, force %, orientation deg, latency ms.
constexpr Figures kOracleFigures{0.1654, 1.593, 1.039, 19.00};
constexpr Figures kFittedFigures{0.1655, 1.601, 1.033, 19.00};
constexpr Figures kMismatchFigures{0.1908, 11.00, 0.645, 11.36};
constexpr Figures kTableFigures{0.1888, 2.112, 0.648, 19.41};
constexpr Figures kKernelFigures{0.1641, 8.634, 0.709, 18.31};
constexpr Figures kTableKernelFigures{0.1610, 3.923, 0.711, 18.31};
constexpr Figures kMonotoneFigures{0.1884, 3.346, 0.677, 11.81};
constexpr Figures kMonotoneKernelFigures{0.1715, 2.453, 1.078, 18.27};
// The mismatched sensor's force p95 over the oracle's: measured 6.9.
constexpr double kMismatchForceRatio = 3.45;

void ExpectWithin2x(const Samples& s, const Figures& f, const std::string& name) {
  EXPECT_LE(P95(s.centroid_pitch), 2 * f.centroid_pitch) << name;
  EXPECT_LE(P95(s.force_percent), 2 * f.force_percent) << name;
  EXPECT_LE(P95(s.orientation_deg), 2 * f.orientation_deg) << name;
  EXPECT_LE(P95(s.latency_ms), 2 * f.latency_ms) << name;
  // Nothing is lost: every frame of every in-range case reports its contact.
  EXPECT_EQ(s.missed, 0) << name;
  EXPECT_EQ(s.frames, s.cases * Reduced().frames) << name;
}

TEST(AccuracySweep, OracleAndFittedCalibrationOnTheDefaultSensor) {
  const std::vector<Condition> conditions = StandardConditions();
  const Samples& oracle = Sweep(conditions[0]);
  const Samples& fitted = Sweep(conditions[1]);
  Print("oracle", oracle);
  Print("fitted", fitted);
  ExpectWithin2x(oracle, kOracleFigures, "oracle");
  ExpectWithin2x(fitted, kFittedFigures, "fitted");
  // Every true slip found, and nothing else reported (measured 4/4, 4/4 for both).
  EXPECT_EQ(oracle.recalled, oracle.true_slips);
  EXPECT_EQ(oracle.correct, oracle.reported);
  EXPECT_EQ(fitted.recalled, fitted.true_slips);
  EXPECT_EQ(fitted.correct, fitted.reported);
  EXPECT_EQ(oracle.true_slips, 4);
  // The centroid goal (0.05 pitch) is bound by the contact's size against the pitch, not
  // by calibration: contacts 4 mm across (under a taxel) miss it with the true
  // calibration, 15 mm ones come far closer (measured p95 0.170 and 0.057 pitch).
  std::vector<double> small, large;
  for (std::size_t i = 0; i < oracle.static_tag.size(); ++i) {
    ((oracle.static_tag[i] / 100) % 10 == 0 ? small : large).push_back(oracle.centroid_pitch[i]);
  }
  std::printf("[ measured ] oracle centroid p95: 4 mm %.4f, 15 mm %.4f pitch\n", P95(small),
              P95(large));
  EXPECT_GT(P95(small), 0.05);
  EXPECT_LT(P95(large), 0.5 * P95(small));
  // On a sensor that follows the fit's model, the fit is as good as the truth.
  EXPECT_LE(P95(fitted.force_percent), 1.1 * P95(oracle.force_percent));
  EXPECT_LE(P95(fitted.centroid_pitch), 1.1 * P95(oracle.centroid_pitch));
}

TEST(AccuracySweep, MismatchedSensorWithFittedCalibration) {
  const std::vector<Condition> conditions = StandardConditions();
  const Samples& oracle = Sweep(conditions[0]);
  const Samples& mismatch = Sweep(conditions[2]);
  const Samples& table = Sweep(conditions[3]);
  Print("mismatch", mismatch);
  Print("mismatch+table", table);
  ExpectWithin2x(mismatch, kMismatchFigures, "mismatch");
  ExpectWithin2x(table, kTableFigures, "mismatch+table");
  // Slips: every true one found, but false starts besides (measured precision 8/12 and
  // 11/22: the goal 0.99 is not met with the mismatched sensor).
  EXPECT_EQ(mismatch.recalled, mismatch.true_slips);
  EXPECT_GE(mismatch.correct, 0.5 * (8.0 / 12) * mismatch.reported);
  EXPECT_GE(table.correct, 0.5 * (11.0 / 22) * table.reported);
  // The mismatch is there: the force error of the fitted calibration grows.
  EXPECT_GE(P95(mismatch.force_percent), kMismatchForceRatio * P95(oracle.force_percent));
}

TEST(AccuracySweep, ForceErrorIsBoundByTheSaturationShape) {
  // The force goal (2 %) is not met with the mismatched sensor. The lab preset with all
  // effects but the tanh saturation switched off keeps most of the error; with only it
  // switched off most is gone: the fit's exponential cannot follow a tanh curve (the
  // fit's residual rises from 2.0 to 15 counts RMS). The response table fitted from the
  // session's uniform loads removes part of it.
  const Samples& mismatch = Sweep(StandardConditions()[2]);
  const Samples& table = Sweep(StandardConditions()[3]);
  const Samples& only = Sweep(LabWithOnly("saturation_shape", Calibration::kFitted), true);
  const Samples& without = Sweep(LabWithout("saturation_shape", Calibration::kFitted), true);
  Print("only tanh", only);
  Print("without tanh", without);
  EXPECT_GE(P95(only.force_percent), 0.7 * P95(mismatch.force_percent));
  EXPECT_LE(P95(without.force_percent), 0.6 * P95(mismatch.force_percent));
  EXPECT_LE(P95(table.force_percent), 0.7 * P95(mismatch.force_percent));
  EXPECT_GT(P95(mismatch.force_percent), 2);  // the goal, not met: this test shows why
}

TEST(AccuracySweep, ResponseTableMeasuredFromTheTareLosesTheOffsetBias) {
  // On the tanh alone the exponential fit biases every taxel's offset (it absorbs part of
  // the shape's misfit: measured −11.7 counts on average, ≈ 100 Pa at 0.11 counts/Pa). A
  // table measured from those offsets is shifted by as much against the pipeline's
  // readings, which start from its tare: every loaded taxel reads ≈ 100 Pa low, most of
  // the table's remaining force bias. TareOffsets measures the table from the session's
  // leading zero-load frames instead (what `vtpipe calibrate --response-table` and the
  // sweep's table conditions do).
  const Condition c = LabWithOnly("saturation_shape", Calibration::kFittedTable);
  TactileSimModel model(SensorParams(c, 1));
  const CalibrationRecording rec = RecordLabCalibration(model);
  const CalibrationFit fit = FitCalibration(rec);
  const CalibrationFit tared = TareOffsets(rec, fit);
  const CalibrationFit truth = TrueCalibrationFit(model.TrueCalibration());
  double fit_bias = 0, tared_bias = 0;
  int live = 0;
  for (std::size_t k = 0; k < truth.offset_counts.size(); ++k) {
    if (!(fit.gain_counts_per_pa[k] > 0)) continue;
    fit_bias += fit.offset_counts[k] - truth.offset_counts[k];
    tared_bias += tared.offset_counts[k] - truth.offset_counts[k];
    ++live;
  }
  fit_bias /= live;
  tared_bias /= live;
  const CalibrationData from_fit = ToCalibrationDataWithTable(fit, FitResponseTable(rec, fit));
  const Samples before = MeasureStatic(c, from_fit, 1, Reduced());
  const Samples& after = Sweep(c, true);
  std::printf(
      "[ measured ] only tanh, offset bias: fit %.2f, tared %.2f counts; force with the table "
      "from the fit's offsets p50 %.3f p95 %.3f %%, from the tare p50 %.3f p95 %.3f %%\n",
      fit_bias, tared_bias, Quantile(before.force_percent, 0.5), P95(before.force_percent),
      Quantile(after.force_percent, 0.5), P95(after.force_percent));
  EXPECT_LT(fit_bias, -5.8);                            // measured −11.7
  EXPECT_LT(std::abs(tared_bias), 0.4);                 // measured −0.20
  EXPECT_LE(Quantile(after.force_percent, 0.5), 1.03);  // measured 0.513 %
  EXPECT_LE(P95(after.force_percent), 3.6);             // measured 1.79 % (from the fit: 4.02)
  EXPECT_LE(Quantile(after.force_percent, 0.5), 0.5 * Quantile(before.force_percent, 0.5));
}

constexpr const char* kHoldCulprit = "far_coupling";

/// False SlipStarted events over a static hold of `hold_s` on sensor 1 under `c`.
int HoldFalseSlips(const Condition& c, double hold_s) {
  Grid g = Reduced();
  g.slip_speeds_m_s.clear();
  g.hold_s = hold_s;
  return MeasureSlip(c, Calibrate(c, 1, WorkDir()), 1, g).hold_false_slips;
}

TEST(AccuracySweep, FalseSlipsInAHoldAreBoundByTheFarCrosstalk) {
  // The 60 s hold goal (0 false slips) holds on the default sensor (bench: 0 in 10 × 60 s)
  // and not on the mismatched one (9034 in 10 × 60 s). A 10 s hold here (measured: oracle
  // 0, lab preset 39, only the far crosstalk 48, the lab preset without it 0; bench by
  // effect: every other effect alone gives 0). The fit models crosstalk as 4-neighbour
  // coupling only: its ratio absorbs the far part (0.046 against 0.03), the deconvolution
  // then rings around the contact and its rim taxels flicker across the threshold.
  const int oracle = HoldFalseSlips(StandardConditions()[0], 10);
  const int mismatch = HoldFalseSlips(StandardConditions()[2], 10);
  const int only = HoldFalseSlips(LabWithOnly(kHoldCulprit, Calibration::kFitted), 10);
  const int without = HoldFalseSlips(LabWithout(kHoldCulprit, Calibration::kFitted), 10);
  std::printf("[ measured ] false slips in 10 s: oracle %d, mismatch %d, only %s %d, without %d\n",
              oracle, mismatch, kHoldCulprit, only, without);
  EXPECT_EQ(oracle, 0);
  EXPECT_GT(mismatch, 0);
  EXPECT_GT(only, 0);
  EXPECT_EQ(without, 0);
}

TEST(AccuracySweep, CouplingKernelFitRemovesTheFalseSlips) {
  // The calibration fitted with a coupling kernel (one coefficient per neighbour offset
  // within 3 pitches, `vtpipe calibrate --crosstalk-kernel 3`) instead of the 4-neighbour
  // ratio takes the far crosstalk and the scan ghost: no ringing, no false slips in the
  // hold (the 4-neighbour fit: 39 in 10 s, above), every slip start a true one.
  const std::vector<Condition> kernel = KernelConditions();
  const Samples& mismatch = Sweep(StandardConditions()[2]);
  const Samples& table = Sweep(StandardConditions()[3]);
  const Samples& with_kernel = Sweep(kernel[0]);
  const Samples& table_kernel = Sweep(kernel[1]);
  Print("mismatch+kernel", with_kernel);
  Print("mm+table+kernel", table_kernel);
  ExpectWithin2x(with_kernel, kKernelFigures, "mismatch+kernel");
  ExpectWithin2x(table_kernel, kTableKernelFigures, "mismatch+table+kernel");
  EXPECT_EQ(with_kernel.recalled, with_kernel.true_slips);
  EXPECT_EQ(with_kernel.correct, with_kernel.reported);
  EXPECT_EQ(table_kernel.recalled, table_kernel.true_slips);
  EXPECT_EQ(table_kernel.correct, table_kernel.reported);
  const int hold_kernel = HoldFalseSlips(kernel[0], 10);
  const int hold_only_far =
      HoldFalseSlips(LabWithOnly(kHoldCulprit, Calibration::kFittedKernel), 10);
  std::printf("[ measured ] false slips in 10 s with the kernel: mismatch %d, only %s %d\n",
              hold_kernel, kHoldCulprit, hold_only_far);
  EXPECT_EQ(hold_kernel, 0);
  EXPECT_EQ(hold_only_far, 0);
  // The force error falls with it: the ratio no longer absorbs the far part (0.046
  // against the true 0.03) to deconvolve too much of every contact (measured p95 11.0 →
  // 8.63 %). With the table it does not: the kernel is fitted through the exponential
  // response, and on the tanh its taps absorb part of the misfit (up to 0.005 off, some
  // negative), which the table does not undo (measured 2.11 % without the kernel, 3.92 %
  // with it): the slips want the kernel, the force the ratio, until the kernel is fitted
  // through a response of the right shape.
  std::printf("[ measured ] force p95: mismatch %.3f -> +kernel %.3f, +table %.3f -> %.3f %%\n",
              P95(mismatch.force_percent), P95(with_kernel.force_percent), P95(table.force_percent),
              P95(table_kernel.force_percent));
  EXPECT_LE(P95(with_kernel.force_percent), 0.9 * P95(mismatch.force_percent));
  EXPECT_LE(P95(table_kernel.force_percent), 0.7 * P95(with_kernel.force_percent));
  EXPECT_GT(P95(table_kernel.force_percent), P95(table.force_percent));
  EXPECT_GT(P95(table_kernel.force_percent), 2);  // the force goal: still not met
}

TEST(AccuracySweep, MonotoneResponseFitTakesTheSaturationShape) {
  // The fit's response a flexible monotone curve fitted with the rest
  // (`vtpipe calibrate --response-shape monotone`) instead of the exponential: the tanh no
  // longer leaks into the offsets and the crosstalk, and with the kernel the slips keep
  // what the kernel gave them.
  const std::vector<Condition> monotone = MonotoneConditions();
  const Samples& mismatch = Sweep(StandardConditions()[2]);
  const Samples& table = Sweep(StandardConditions()[3]);
  const Samples& table_kernel = Sweep(KernelConditions()[1]);
  const Samples& ratio = Sweep(monotone[0]);
  const Samples& kernel = Sweep(monotone[1]);
  Print("mm+monotone", ratio);
  Print("mm+monot+kernel", kernel);
  ExpectWithin2x(ratio, kMonotoneFigures, "mismatch+monotone");
  ExpectWithin2x(kernel, kMonotoneKernelFigures, "mismatch+monotone+kernel");
  // With the ratio the far crosstalk still rings (measured precision 10/20); with the
  // kernel every slip start is a true one (5/5), and no false slip in the hold.
  EXPECT_EQ(ratio.recalled, ratio.true_slips);
  EXPECT_GE(ratio.correct, 0.5 * (10.0 / 20) * ratio.reported);
  EXPECT_EQ(kernel.recalled, kernel.true_slips);
  EXPECT_EQ(kernel.correct, kernel.reported);
  const int hold = HoldFalseSlips(monotone[1], 10);
  std::printf(
      "[ measured ] force p95: mismatch %.3f, +table %.3f, +table+kernel %.3f, +monotone "
      "%.3f, +monotone+kernel %.3f %%; false slips in 10 s with monotone+kernel %d\n",
      P95(mismatch.force_percent), P95(table.force_percent), P95(table_kernel.force_percent),
      P95(ratio.force_percent), P95(kernel.force_percent), hold);
  EXPECT_EQ(hold, 0);
  // The force error: the monotone fit takes most of the exponential's (measured 11.0 →
  // 3.35 %), and with the kernel the kernel is no longer biased by the shape's misfit:
  // 3.92 % with the table and kernel → 2.45 % (the table alone 2.11 %).
  EXPECT_LE(P95(ratio.force_percent), 0.4 * P95(mismatch.force_percent));
  EXPECT_LE(P95(kernel.force_percent), 0.75 * P95(table_kernel.force_percent));
}

TEST(AccuracySweep, ForceWithTheMonotoneFitIsBoundByTheAreaSpread) {
  // With the monotone response and the kernel the force goal (2 %) is still not met; of
  // the lab effects the per-taxel sensing area is what the fit cannot take (a spatial
  // filter by the contact's curvature, invisible to uniform loads).
  const Samples& lab = Sweep(MonotoneConditions()[1]);
  const Samples& without =
      Sweep(LabWithout("area_spread", Calibration::kFittedMonotoneKernel), true);
  const Samples& only = Sweep(LabWithOnly("area_spread", Calibration::kFittedMonotoneKernel), true);
  const Samples& oracle = Sweep(StandardConditions()[0]);
  Print("mm+mono+k w/o area", without);
  Print("only area +mono+k", only);
  std::printf(
      "[ measured ] force p95: monotone+kernel %.3f, without area spread %.3f, only it %.3f, "
      "oracle %.3f %%\n",
      P95(lab.force_percent), P95(without.force_percent), P95(only.force_percent),
      P95(oracle.force_percent));
  // Measured 2.45 % (lab preset), 2.18 % without the area spread, 2.45 % with only it
  // (the oracle 1.59 %).
  EXPECT_GT(P95(lab.force_percent), 2);  // the goal, not met: this test shows why
  EXPECT_GE(P95(only.force_percent), 0.9 * P95(lab.force_percent));
  EXPECT_GE(P95(only.force_percent), 1.3 * P95(oracle.force_percent));
  EXPECT_LE(P95(without.force_percent), 0.95 * P95(lab.force_percent));
  EXPECT_LE(P95(only.force_percent), 2 * 2.446);
  EXPECT_LE(P95(without.force_percent), 2 * 2.184);
}

}  // namespace
}  // namespace vtp::sweep
