#include "stages/tactile/calibration_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "pipeline/config_error.h"
#include "stages/sim/calibration_fit_sim.h"
#include "stages/sim/lab_calibration_session.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/calibration_core.h"
#include "stages/tactile/calibration_fit_csv.h"
#include "tests/stages/tactile/true_coupling.h"
#include "tests/testing/temp_path.h"

namespace vtp {
namespace {

/// The simulator's defaults: noise, gain and offset spread, drift, crosstalk, saturation,
/// one dead taxel.
TactileSimParams DefaultSim() { return TactileSimParams{}; }

bool IsDead(const CalibrationFit& fit, int i) {
  return std::binary_search(fit.dead.begin(), fit.dead.end(), i);
}

struct Errors {
  double gain_rel = 0;  // max |ĝ/g − 1|
  double offset = 0;    // max |ô − o|, counts
  double drift = 0;     // max |d̂ − d|, counts/s
};

Errors Compare(const CalibrationFit& fit, const CalibrationFit& truth) {
  Errors e;
  for (int i = 0; i < truth.taxels(); ++i) {
    if (IsDead(truth, i)) continue;
    const auto k = static_cast<std::size_t>(i);
    e.gain_rel =
        std::max(e.gain_rel, std::abs(fit.gain_counts_per_pa[k] / truth.gain_counts_per_pa[k] - 1));
    e.offset = std::max(e.offset, std::abs(fit.offset_counts[k] - truth.offset_counts[k]));
    e.drift = std::max(e.drift, std::abs(fit.drift_counts_per_s[k] - truth.drift_counts_per_s[k]));
  }
  return e;
}

TEST(CalibrationFit, RecoversTheSimulatorsTrueParameters) {
  TactileSimModel model(DefaultSim());
  const CalibrationRecording rec = RecordSimCalibration(model, SimCalibrationSession{});
  const CalibrationFit fit = FitCalibration(rec);
  const CalibrationFit truth = TrueCalibrationFit(model.TrueCalibration());

  EXPECT_TRUE(fit.converged);
  EXPECT_EQ(fit.dead, truth.dead);
  const Errors e = Compare(fit, truth);
  RecordProperty("max_gain_error", std::to_string(e.gain_rel));
  RecordProperty("max_offset_error_counts", std::to_string(e.offset));
  std::printf(
      "gain %.4f %%, offset %.3f counts, drift %.4f counts/s, ratio %.6f (%.6f), "
      "p_sat %.1f (%.1f) Pa, rms %.3f counts, %d iterations\n",
      100 * e.gain_rel, e.offset, e.drift, fit.coupling_ratio, truth.coupling_ratio,
      fit.saturation_pressure_pa, truth.saturation_pressure_pa, fit.rms_counts_all, fit.iterations);
  EXPECT_LT(e.gain_rel, 0.002);  // 0.2 % (target 1 %)
  EXPECT_LT(e.offset, 1.0);
  EXPECT_LT(e.drift, 0.2);
  EXPECT_NEAR(fit.coupling_ratio, truth.coupling_ratio, 0.001);                     // target 0.005
  EXPECT_NEAR(fit.saturation_pressure_pa / truth.saturation_pressure_pa, 1, 0.01);  // target 5 %
  // Noise 2 counts plus rounding (1/12): the residual is the noise, not model error.
  EXPECT_NEAR(fit.rms_counts_all, std::sqrt(4 + 1.0 / 12), 0.1);
}

TEST(CalibrationFit, RecoversAScanGhostWhenAsked) {
  // A row-scanned array: the 3 % neighbour coupling plus a 3 % one-sided ghost.
  TactileSimParams params = DefaultSim();
  params.scan_ghost_ratio = 0.03;
  TactileSimModel model(params);
  const CalibrationRecording rec = RecordSimCalibration(model, SimCalibrationSession{});
  CalibrationFitOptions options;
  options.fit_scan_ghost = true;
  const CalibrationFit fit = FitCalibration(rec, options);
  const CalibrationFit truth = TrueCalibrationFit(model.TrueCalibration());
  EXPECT_TRUE(fit.converged);
  const Errors e = Compare(fit, truth);
  std::printf("ghost %.6f (%.6f), ratio %.6f (%.6f), gain %.4f %%, rms %.3f counts\n",
              fit.scan_ghost_ratio, truth.scan_ghost_ratio, fit.coupling_ratio,
              truth.coupling_ratio, 100 * e.gain_rel, fit.rms_counts_all);
  EXPECT_NEAR(fit.scan_ghost_ratio, 0.03, 0.001);
  EXPECT_NEAR(fit.coupling_ratio, 0.03, 0.001);
  EXPECT_LT(e.gain_rel, 0.002);
  EXPECT_NEAR(fit.rms_counts_all, std::sqrt(4 + 1.0 / 12), 0.1);
  // Its file holds non-symmetric triplets, C_i,i−1 = ratio + ghost.
  const CalibrationData data = ToCalibrationData(fit);
  EXPECT_FALSE(data.crosstalk_symmetric);
  EXPECT_FALSE(data.Coupling().symmetric());
  // Without the option the ghost is not fitted, and the ratio absorbs part of it.
  const CalibrationFit plain = FitCalibration(rec);
  EXPECT_EQ(plain.scan_ghost_ratio, 0);
  EXPECT_TRUE(ToCalibrationData(plain).crosstalk_symmetric);
}

using vtp::testing::TrueCoupling;

TEST(CalibrationFit, FitsADistanceDependentOneSidedCouplingKernel) {
  // The lab preset's far coupling (up to 3 pitches) and one-sided scan ghost (4 columns
  // back), on the default sensor otherwise; the lab session (bladder steps and a punch on
  // a 3 × 3 grid).
  TactileSimParams params = DefaultSim();
  params.mismatch.coupling_far_ratio = 0.005;
  params.mismatch.scan_ghost_decay = 0.4;
  params.scan_ghost_ratio = 0.02;
  TactileSimModel model(params);
  const CalibrationRecording rec = RecordLabCalibration(model);
  CalibrationFitOptions options;
  options.coupling_kernel_radius_pitches = 3;
  const CalibrationFit fit = FitCalibration(rec, options);
  EXPECT_TRUE(fit.converged);
  ASSERT_EQ(fit.coupling_kernel.size(), 28u);  // offsets within 3 pitches
  EXPECT_EQ(fit.coupling_ratio, 0);
  double worst = 0, sum = 0, true_sum = 0;
  for (const CouplingKernelTap& tap : fit.coupling_kernel) {
    const double truth = TrueCoupling(tap.drow, tap.dcol, 0.03, 0.005, 0.02, 0.4);
    worst = std::max(worst, std::abs(tap.value - truth));
    sum += tap.value;
    true_sum += truth;
  }
  const CalibrationFit plain = FitCalibration(rec);
  std::printf(
      "kernel: worst tap error %.5f, sum %.5f (true %.5f), rms %.3f counts; 4-neighbour fit: "
      "ratio %.5f, rms %.3f counts\n",
      worst, sum, true_sum, fit.rms_counts_all, plain.coupling_ratio, plain.rms_counts_all);
  EXPECT_LT(worst, 0.0012);            // measured 0.0006 (the taps are 0.0005 .. 0.05)
  EXPECT_NEAR(sum, true_sum, 0.0003);  // measured 0.00014
  // The kernel leaves the noise (2 counts plus rounding); the ratio alone cannot.
  EXPECT_NEAR(fit.rms_counts_all, std::sqrt(4 + 1.0 / 12), 0.1);
  EXPECT_GT(plain.rms_counts_all, fit.rms_counts_all + 0.47);  // measured 2.96 against 2.02
  EXPECT_TRUE(plain.coupling_kernel.empty());
  EXPECT_TRUE(ToCalibrationData(plain).crosstalk_kernel.empty());
  // Its file holds the kernel; the matrix is one-sided.
  const CalibrationData data = ToCalibrationData(fit, options);
  EXPECT_EQ(data.crosstalk_kernel, fit.coupling_kernel);
  EXPECT_TRUE(data.crosstalk_triplets.empty());
  EXPECT_FALSE(data.Coupling().symmetric());
}

TEST(CalibrationFit, WrittenFileReproducesTheTruePressureOnNewFrames) {
  TactileSimParams params = DefaultSim();
  TactileSimModel model(params);
  const CalibrationFit fit = FitCalibration(RecordSimCalibration(model, SimCalibrationSession{}));
  const CalibrationData data = ToCalibrationData(fit);
  const std::string path = vtp::testing::TempPath("calibration_fit.yaml");
  WriteCalibrationFile(path, data);
  const CalibrationData read = ReadCalibrationFile(path);
  EXPECT_EQ(read, data);
  ASSERT_EQ(read.pwl.size(), 1u);
  EXPECT_DOUBLE_EQ(read.crosstalk_ratio, fit.coupling_ratio);

  // New frames from the same sensor (same seed: same calibration), a press elsewhere.
  params.start_x_m = -0.012;
  params.start_y_m = 0.006;
  params.path_radius_m = 0.01;
  TactileSimModel fresh(params);
  TaxelCalibratorOptions options;
  options.tare_frames = 0;  // the fitted offsets are the baseline
  options.drift_tau_s = 0;
  TaxelCalibrator calibrator(read, options);
  TactileFrame frame;
  ContactTruth truth;
  const int n = params.rows * params.cols;
  std::vector<float> pressure(static_cast<std::size_t>(n));
  const double area_m2 = params.pitch_m * params.pitch_m;
  double max_error_pa = 0, sum_sq = 0, peak_pa = 0;
  int count = 0;
  for (int k = 0; k < 40; ++k) {
    const double t_s = 0.05 * k;  // 0 .. 2 s: drift stays under 1 count
    fresh.Render(t_s, frame, truth);
    ASSERT_EQ(calibrator.Calibrate(std::span<const float>(frame.values.data(), n), 0.05, pressure),
              CalibrationStatus::kCalibrated);
    for (int i = 0; i < n; ++i) {
      if (IsDead(fit, i)) continue;
      const double true_pa = fresh.TaxelForces()[static_cast<std::size_t>(i)] / area_m2;
      const double e = pressure[static_cast<std::size_t>(i)] - true_pa;
      max_error_pa = std::max(max_error_pa, std::abs(e));
      peak_pa = std::max(peak_pa, true_pa);
      sum_sq += e * e;
      ++count;
    }
  }
  const double rms_pa = std::sqrt(sum_sq / count);
  std::printf("reproduced pressure: rms %.1f Pa, max %.1f Pa (peak %.0f Pa)\n", rms_pa,
              max_error_pa, peak_pa);
  EXPECT_GT(peak_pa, 5e3);
  // Noise 2 counts ≈ 20 Pa per taxel, a little more after the crosstalk solve.
  EXPECT_LT(rms_pa, 30);
  EXPECT_LT(max_error_pa, 150);
}

TEST(CalibrationFit, LinearSensorGetsNoCurveAndExactParameters) {
  TactileSimParams params = DefaultSim();
  params.saturation_pressure_pa = 0;
  params.noise_counts = 0.5;
  TactileSimModel model(params);
  const CalibrationFit fit = FitCalibration(RecordSimCalibration(model, SimCalibrationSession{}));
  const Errors e = Compare(fit, TrueCalibrationFit(model.TrueCalibration()));
  EXPECT_LT(e.gain_rel, 0.001);
  EXPECT_LT(e.offset, 0.5);
  EXPECT_NEAR(fit.coupling_ratio, 0.03, 5e-4);
  // κ = 1/p_sat comes out at (or a rounding away from) zero: p_sat 0 or beyond 10 MPa.
  EXPECT_TRUE(fit.saturation_pressure_pa == 0 || fit.saturation_pressure_pa > 1e7)
      << fit.saturation_pressure_pa;
}

TEST(CalibrationFit, InvertedSensorWritesNegativeGains) {
  TactileSimParams params = DefaultSim();
  params.inverted = true;
  TactileSimModel model(params);
  const CalibrationFit fit = FitCalibration(RecordSimCalibration(model, SimCalibrationSession{}));
  const Errors e = Compare(fit, TrueCalibrationFit(model.TrueCalibration()));
  EXPECT_LT(e.gain_rel, 0.002);
  EXPECT_LT(e.offset, 1.0);
  const CalibrationData data = ToCalibrationData(fit);
  for (int i = 0; i < data.taxels(); ++i) {
    EXPECT_LT(data.gain_pa_per_count[static_cast<std::size_t>(i)], 0);
    EXPECT_GT(data.offset_counts[static_cast<std::size_t>(i)], 3900);
  }
}

TEST(CalibrationFit, CsvRoundTripGivesTheSameFit) {
  TactileSimParams params = DefaultSim();
  params.rows = 8;
  params.cols = 8;
  params.pitch_m = 0.002;  // the grasping paper's 8 × 8 arrays
  params.counts_per_n = 25000;
  params.contact_radius_m = 0.003;
  params.path_radius_m = 0.004;
  params.peak_force_n = 0.4;
  TactileSimModel model(params);
  SimCalibrationSession session;
  session.press_frames = 80;
  const CalibrationRecording rec = RecordSimCalibration(model, session);
  const std::string csv = vtp::testing::TempPath("calibration_fit.csv");
  const std::string fields = vtp::testing::TempPath("calibration_fit_pressure.csv");
  WriteCalibrationCsv(csv, fields, rec);
  const CalibrationRecording read = ReadCalibrationCsv(csv, fields, 8, 8);
  ASSERT_EQ(read.samples.size(), rec.samples.size());
  const CalibrationFit a = FitCalibration(rec);
  const CalibrationFit b = FitCalibration(read);
  for (int i = 0; i < 64; ++i) {
    EXPECT_NEAR(a.gain_counts_per_pa[static_cast<std::size_t>(i)],
                b.gain_counts_per_pa[static_cast<std::size_t>(i)], 1e-9);
  }
  EXPECT_NEAR(a.coupling_ratio, b.coupling_ratio, 1e-9);
  const Errors e = Compare(b, TrueCalibrationFit(model.TrueCalibration()));
  EXPECT_LT(e.gain_rel, 0.005);
  EXPECT_LT(e.offset, 1.0);
  EXPECT_NEAR(b.coupling_ratio, 0.03, 0.005);
  EXPECT_NEAR(b.saturation_pressure_pa / 50e3, 1, 0.05);
}

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = vtp::testing::TempPath(name);
  std::ofstream(path) << text;
  return path;
}

void ExpectCsvError(const std::string& text, const std::string& expected,
                    const std::string& pressure = "") {
  const std::string path = Write("bad.csv", text);
  const std::string pressure_path = pressure.empty() ? "" : Write("bad_pressure.csv", pressure);
  try {
    ReadCalibrationCsv(path, pressure_path, 1, 2);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

TEST(CalibrationCsv, ErrorsNameFileAndLine) {
  const std::string header = "# comment\nload_id,t_s,known_kind,known_value,taxel_0,taxel_1\n";
  ExpectCsvError(header + "0,0,uniform,0,100,101\n1,0.1,uniform,10,100\n",
                 "bad.csv:4: 5 columns; expected 6");
  ExpectCsvError(header + "0,0,uniform,0,100,nan\n", "bad.csv:3: taxel_1: 'nan' is not finite");
  ExpectCsvError(header + "0,0,uniform,x,100,101\n", "bad.csv:3: known_value: 'x' is not a number");
  ExpectCsvError(header + "\n0,0,point,1,100,101\n", "bad.csv:4: known_kind: 'point'");
  ExpectCsvError(header + "2.5,0,uniform,0,100,101\n", "bad.csv:3: load_id: '2.5'");
  ExpectCsvError(header + "3,0,field,1,100,101\n", "bad.csv:3: known_kind field: load_id 3 needs");
  ExpectCsvError(header + "3,0,field,1,100,101\n", "bad.csv:3: known_kind field: load_id 3 is not",
                 "load_id,p_0,p_1\n4,10,20\n");
  ExpectCsvError(header + "3,0,field,1,100,101\n", "bad_pressure.csv:3: load_id 4 is given twice",
                 "load_id,p_0,p_1\n4,10,20\n4,1,2\n");
  ExpectCsvError(header + "3,0,field,1,100,101\n", "bad_pressure.csv:2: 2 columns; expected 3",
                 "load_id,p_0,p_1\n4,10\n");
  try {
    ReadCalibrationCsv(vtp::testing::TempPath("missing.csv"), "", 1, 2);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.csv:0: cannot open"), std::string::npos);
  }
}

TEST(CalibrationCsv, ReadsUniformAndFieldFrames) {
  const std::string path = Write("ok.csv",
                                 "load_id,t_s,known_kind,known_value,taxel_0,taxel_1\n"
                                 "0,0,uniform,0,100,101\n"
                                 "1,0.5,uniform,1e4,600,601\n"
                                 "2,1.0,field,2,300,150\n");
  const std::string fields = Write("ok_pressure.csv", "2,1000,500\n");
  const CalibrationRecording rec = ReadCalibrationCsv(path, fields, 1, 2);
  ASSERT_EQ(rec.samples.size(), 3u);
  EXPECT_EQ(rec.samples[1].pressure_pa, (std::vector<double>{1e4, 1e4}));
  EXPECT_EQ(rec.samples[2].pressure_pa, (std::vector<double>{2000, 1000}));
  EXPECT_EQ(rec.samples[2].raw_counts, (std::vector<float>{300, 150}));
  EXPECT_DOUBLE_EQ(rec.samples[2].t_s, 1.0);
}

TEST(CalibrationFit, RejectsRecordingsThatCannotDetermineTheModel) {
  CalibrationRecording rec;
  rec.rows = 1;
  rec.cols = 2;
  rec.samples.push_back({0, 0, {0, 0}, {100, 100}});
  rec.samples.push_back({1, 1, {1e4, 1e4}, {200, 200}});
  EXPECT_THROW(FitCalibration(rec), std::invalid_argument);  // 2 loads
  rec.samples.push_back({2, 2, {2e4, 2e4}, {300, NAN}});
  EXPECT_THROW(FitCalibration(rec), std::invalid_argument);  // NaN
}

}  // namespace
}  // namespace vtp
