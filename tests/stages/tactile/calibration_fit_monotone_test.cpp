// FitCalibration with a monotone response curve (ResponseShape::kMonotone) on a sensor whose
// saturation is not the fit's exponential, and the curve itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/config_error.h"
#include "stages/sim/calibration_fit_sim.h"
#include "stages/sim/lab_calibration_session.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/calibration_fit.h"
#include "stages/tactile/calibration_response_curve.h"
#include "tests/stages/tactile/true_coupling.h"
#include "tests/testing/temp_path.h"

namespace vtp {
namespace {

using vtp::testing::TrueCoupling;

TEST(MonotoneResponseCurve, IsTheIntegralOfItsInterpolatedSlopes) {
  const MonotoneResponseCurve curve(2.0, {1.0, 0.5, 0.25, 0.4});
  EXPECT_EQ(curve.segments(), 3);
  EXPECT_DOUBLE_EQ(curve.range(), 6.0);
  EXPECT_DOUBLE_EQ(curve.Value(0), 0);
  EXPECT_DOUBLE_EQ(curve.Value(2), 1.5);  // 2 · (1 + 0.5)/2
  EXPECT_DOUBLE_EQ(curve.Value(6), 1.5 + 0.75 + 0.65);
  EXPECT_DOUBLE_EQ(curve.Value(7), 2.9 + 0.4);  // past the last knot: its slope
  EXPECT_DOUBLE_EQ(curve.Value(-1), -1);        // below 0: slope 1
  EXPECT_DOUBLE_EQ(curve.Slope(3), 0.375);
  // Slope is R', and the derivatives by each knot's slope match finite differences.
  std::vector<double> d;
  for (const double q : {-0.5, 0.3, 1.0, 2.0, 3.7, 5.99, 6.5, 9.0}) {
    const double h = 1e-6;
    EXPECT_NEAR(curve.Slope(q), (curve.Value(q + h) - curve.Value(q - h)) / (2 * h), 1e-6) << q;
    curve.SlopeDerivatives(q, d);
    ASSERT_EQ(d.size(), 4u);
    for (std::size_t k = 0; k < 4; ++k) {
      std::vector<double> up = curve.slopes(), down = curve.slopes();
      up[k] += h;
      down[k] -= h;
      const double fd =
          (MonotoneResponseCurve(2.0, up).Value(q) - MonotoneResponseCurve(2.0, down).Value(q)) /
          (2 * h);
      EXPECT_NEAR(d[k], fd, 1e-7) << "q " << q << ", slope " << k;
    }
  }
  for (double q = -1; q < 10; q += 0.01) EXPECT_LT(curve.Value(q), curve.Value(q + 0.01));
  EXPECT_DOUBLE_EQ(curve.Value(1e300), 0.4 * 1e300);  // far past the knots: no int overflow
  EXPECT_TRUE(std::isnan(curve.Value(NAN)));
  EXPECT_THROW(MonotoneResponseCurve(0.0, {1, 1}), std::invalid_argument);
  EXPECT_THROW(MonotoneResponseCurve(1.0, {1}), std::invalid_argument);
  EXPECT_THROW(MonotoneResponseCurve(1.0, {1, 0}), std::invalid_argument);
  EXPECT_THROW(MonotoneResponseCurve(1.0, {1, NAN}), std::invalid_argument);
}

/// The default sensor with a tanh saturation, the lab preset's far coupling (up to 3
/// pitches) and one-sided scan ghost (4 columns back), calibrated with a lab session.
struct TanhSensor {
  TactileSimParams params;
  CalibrationRecording rec;
  TanhSensor() {
    params.mismatch.saturation_shape = "tanh";
    params.mismatch.coupling_far_ratio = 0.005;
    params.mismatch.scan_ghost_decay = 0.4;
    params.scan_ghost_ratio = 0.02;
    TactileSimModel model(params);
    rec = RecordLabCalibration(model);
  }
};

const TanhSensor& Tanh() {
  static const TanhSensor sensor;
  return sensor;
}

double WorstTapError(const CalibrationFit& fit) {
  double worst = 0;
  for (const CouplingKernelTap& tap : fit.coupling_kernel) {
    worst = std::max(
        worst, std::abs(tap.value - TrueCoupling(tap.drow, tap.dcol, 0.03, 0.005, 0.02, 0.4)));
  }
  return worst;
}

CalibrationFitOptions KernelOptions(ResponseShape shape) {
  CalibrationFitOptions options;
  options.coupling_kernel_radius_pitches = 3;
  options.response_shape = shape;
  return options;
}

TEST(CalibrationFitMonotone, RecoversTheKernelAndTheTanhCurveWhereTheExponentialCannot) {
  const TanhSensor& s = Tanh();
  const CalibrationFit expo = FitCalibration(s.rec, KernelOptions(ResponseShape::kExponential));
  const CalibrationFit mono = FitCalibration(s.rec, KernelOptions(ResponseShape::kMonotone));
  ASSERT_EQ(mono.coupling_kernel.size(), 28u);
  ASSERT_EQ(mono.response_curve.segments(), 8);
  EXPECT_EQ(mono.saturation_pressure_pa, 0);
  EXPECT_TRUE(expo.response_curve.empty());
  const double expo_worst = WorstTapError(expo), mono_worst = WorstTapError(mono);
  // The true curve: p_sat·tanh(q/p_sat) (slope 1 at zero load, as the fit's).
  const double p_sat = s.params.saturation_pressure_pa;
  const double q_top = mono.response_curve.range();
  double worst_curve = 0, worst_expo_curve = 0;
  for (int k = 1; k <= 100; ++k) {
    const double q = q_top * k / 100.0;
    const double truth = p_sat * std::tanh(q / p_sat);
    worst_curve = std::max(worst_curve, std::abs(FittedResponse(mono, q) / truth - 1));
    worst_expo_curve = std::max(worst_expo_curve, std::abs(FittedResponse(expo, q) / truth - 1));
  }
  double offset_mean = 0;
  int live = 0;
  const CalibrationFit truth = TrueCalibrationFit(TactileSimModel(s.params).TrueCalibration());
  for (int i = 0; i < mono.taxels(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!(mono.gain_counts_per_pa[k] > 0) || !(truth.gain_counts_per_pa[k] > 0)) continue;
    offset_mean += mono.offset_counts[k] - truth.offset_counts[k];
    ++live;
  }
  offset_mean /= live;
  std::printf(
      "tanh sensor, kernel 3: worst tap error exponential %.5f, monotone %.5f; curve worst "
      "%.3f %% (exponential %.3f %%) over 0..%.0f Pa; rms %.3f / %.3f counts; mean offset "
      "error %.3f counts; %d iterations\n",
      expo_worst, mono_worst, 100 * worst_curve, 100 * worst_expo_curve, q_top, expo.rms_counts_all,
      mono.rms_counts_all, offset_mean, mono.iterations);
  EXPECT_TRUE(mono.converged);
  EXPECT_LT(mono_worst, 0.0012);          // measured 0.00060 (exponential 0.0058)
  EXPECT_LT(mono_worst, expo_worst / 4);  // measured 1/9.7
  EXPECT_LT(worst_curve, 0.0055);         // measured 0.275 % (exponential 9.8 %)
  EXPECT_NEAR(mono.rms_counts_all, std::sqrt(4 + 1.0 / 12), 0.1);  // the noise
  EXPECT_GT(expo.rms_counts_all, mono.rms_counts_all + 1);
  EXPECT_LT(std::abs(offset_mean), 1.0);
}

TEST(CalibrationFitMonotone, FileCarriesTheCurveAsItsSharedResponseTable) {
  const TanhSensor& s = Tanh();
  const CalibrationFitOptions options = KernelOptions(ResponseShape::kMonotone);
  const CalibrationFit fit = FitCalibration(s.rec, options);
  const CalibrationData data = ToCalibrationData(fit, options);
  ASSERT_EQ(data.pwl.size(), 1u);  // one shared curve R⁻¹: the runtime's response table
  const std::string path = vtp::testing::TempPath("monotone_cal.yaml");
  WriteCalibrationFile(path, data);
  const CalibrationData read = ReadCalibrationFile(path);
  EXPECT_EQ(read, data);
  // R⁻¹(R(q)) = q over the range and past it (up to pwl_range × the largest load).
  const PiecewiseLinear& inverse = *read.pwl[0];
  double worst = 0;
  for (double q = 0; q <= 1.9 * fit.max_coupled_pressure_pa; q += 250) {
    const auto x = static_cast<float>(fit.response_curve.Value(q));
    worst = std::max(worst, std::abs(inverse.Map(x) - q));
  }
  EXPECT_LT(worst, 3.0) << "Pa";  // 161 breakpoints over -2.4..96 kPa; measured 1.43 Pa
  std::printf("inverse curve worst %.3f Pa\n", worst);
  // A broken curve in the file is a ConfigError naming file:line:column.
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::string body = text.str();
  const std::size_t at = body.find("pwl: {");
  ASSERT_NE(at, std::string::npos);
  const int line = 1 + static_cast<int>(std::count(body.begin(), body.begin() + at, '\n'));
  body.insert(at + 6, "1e9: 0, ");  // a first breakpoint above the others
  const std::string bad = vtp::testing::TempPath("monotone_bad.yaml");
  std::ofstream(bad) << body;
  try {
    ReadCalibrationFile(bad);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(bad + ":" + std::to_string(line) + ":"), std::string::npos) << what;
    EXPECT_NE(what.find("strictly increasing"), std::string::npos) << what;
  }
}

TEST(CalibrationFitMonotone, FollowsAnExponentialSensorAsTheExponentialFitDoes) {
  // The default sensor: its saturation is the fit's own exponential.
  TactileSimModel model{TactileSimParams{}};
  const CalibrationRecording rec = RecordLabCalibration(model);
  CalibrationFitOptions options;
  options.response_shape = ResponseShape::kMonotone;
  const CalibrationFit fit = FitCalibration(rec, options);
  const CalibrationFit truth = TrueCalibrationFit(model.TrueCalibration());
  double worst = 0;
  for (int k = 1; k <= 100; ++k) {
    const double q = fit.response_curve.range() * k / 100.0;
    worst = std::max(worst, std::abs(FittedResponse(fit, q) / FittedResponse(truth, q) - 1));
  }
  std::printf("exponential sensor: curve worst %.3f %%, ratio %.5f, rms %.3f counts\n", 100 * worst,
              fit.coupling_ratio, fit.rms_counts_all);
  EXPECT_LT(worst, 0.0022);  // measured 0.107 %
  EXPECT_NEAR(fit.coupling_ratio, truth.coupling_ratio, 0.001);
  EXPECT_NEAR(fit.rms_counts_all, std::sqrt(4 + 1.0 / 12), 0.1);
}

}  // namespace
}  // namespace vtp
