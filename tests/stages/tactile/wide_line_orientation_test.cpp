// What bounds the orientation error of the sweep's widest lines on the oracle-calibrated
// default sensor (docs/accuracy.md: 15 mm-wide, 30 mm-long lines at interior positions,
// orientation p95 2.4° over 0.1–5 N, against the goal's 2°). The sweep's lines (Hertz line
// indenter, ContactFeatures' orientation fit) 8 and 15 mm wide, 30 mm long, at interior
// positions (random within ±20 mm of the middle, random angle, a random start 5–60 s into
// the sensor's life) and each of the sweep's forces, on sensor 1, measured four ways: the
// sensor as it is; the same sensor without its noise (noise_counts 0), its chain keeping
// the noisy chain's make threshold and the fit's noise floor (both follow the noise
// estimate: here only the noise differs); without the noise and with a 1 Pa threshold
// (nothing cut, the fit always taken); and the sensor as it is with the fit taken up to
// 2° of its noise σ (fit_max_angle_sigma_rad 0.035 instead of 0.0035).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>
#include <vector>

#include "stages/sim/calibration_fit_sim.h"
#include "stages/sim/random.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/axis_angle.h"
#include "stages/tactile/calibration_fit.h"
#include "tests/testing/tactile_sweep.h"
#include "tests/testing/tactile_sweep_chain.h"

namespace vtp::sweep {
namespace {

constexpr int kPlacements = 12;  // per width and force

constexpr double kWideGateRad = 0.035;

struct Figures {
  int frames = 0;
  double p95_deg = 0, noiseless_p95_deg = 0, uncut_p95_deg = 0, wide_gate_p95_deg = 0;
};

/// Orientation errors (deg) of the line `width_m` wide at `force_n` through ContactFeatures
/// `features`; `noiseless`: the sensor without noise. Also the chain's make threshold in
/// `make_pa` (the last placement's).
std::vector<double> Errors(double width_m, double force_n, bool noiseless,
                           const ContactFeaturesParams& features, double* make_pa) {
  const Condition oracle{"oracle", {}, 0, Calibration::kOracle};
  TactileSimParams sensor = SensorParams(oracle, 1);
  CalibrationFit fit = TrueCalibrationFit(TactileSimModel(sensor).TrueCalibration());
  fit.max_coupled_pressure_pa = 50e3;  // as the sweep's oracle
  const CalibrationData cal = ToCalibrationData(fit);
  if (noiseless) sensor.noise_counts = 0;
  Random r(static_cast<std::uint64_t>(width_m * 1e4) * 131 +
           static_cast<std::uint64_t>(force_n * 100));
  std::vector<double> errors;
  for (int placement = 0; placement < kPlacements; ++placement) {
    const IndenterContact c = InteriorContact(IndenterShape::kLine, force_n, r);
    const double t0 = 5 + 55 * r.Uniform();
    Chain chain(SizedFor(sensor, width_m, force_n), cal, features);
    chain.StepLoad(t0, c, 10, [&](const ContactSet& set, const ContactTruth::Contact& t) {
      // Lines wholly on the array, as the sweep's orientation figures.
      if (t.force_n < 0.999 * force_n) return;
      const ContactSet::Contact* d = Nearest(set, t.x_m, t.y_m);
      if (d == nullptr) return;
      errors.push_back(AxisDistance(d->orientation_rad, t.orientation_rad) / kDeg);
    });
    if (make_pa != nullptr) *make_pa = chain.features().make_threshold_pa();
  }
  return errors;
}

Figures Measure(double width_m, double force_n) {
  const ContactFeaturesParams sweep = Chain::Features(true);
  double make_pa = 0;
  const std::vector<double> noisy = Errors(width_m, force_n, false, sweep, &make_pa);
  ContactFeaturesParams same_thresholds = sweep;
  same_thresholds.threshold_pa = make_pa;
  const std::vector<double> quiet = Errors(width_m, force_n, true, same_thresholds, nullptr);
  ContactFeaturesParams nothing_cut = sweep;
  nothing_cut.threshold_pa = 1;
  const std::vector<double> uncut = Errors(width_m, force_n, true, nothing_cut, nullptr);
  ContactFeaturesParams wide_gate = sweep;
  wide_gate.fit_max_angle_sigma_rad = kWideGateRad;
  const std::vector<double> gated = Errors(width_m, force_n, false, wide_gate, nullptr);
  return {static_cast<int>(noisy.size()), Quantile(noisy, 0.95), Quantile(quiet, 0.95),
          Quantile(uncut, 0.95), Quantile(gated, 0.95)};
}

TEST(WideLineOrientation, AtLowForceTheFitIsRejectedAndTheCutMomentsBoundIt) {
  const double forces[] = {0.1, 0.3, 1.0, 2.0, 5.0};
  Figures f8[5], f15[5];
  for (int w = 0; w < 2; ++w) {
    for (int k = 0; k < 5; ++k) {
      const double width_m = w == 0 ? 0.008 : 0.015;
      const Figures f = Measure(width_m, forces[k]);
      (w == 0 ? f8 : f15)[k] = f;
      std::printf(
          "[ measured ] %2.0f mm-wide line, %.1f N: orientation p95 %.3f deg; without the "
          "noise %.3f deg; without the noise and the cut %.3f deg; the fit taken to 2 deg "
          "%.3f deg (%d frames)\n",
          1e3 * width_m, forces[k], f.p95_deg, f.noiseless_p95_deg, f.uncut_p95_deg,
          f.wide_gate_p95_deg, f.frames);
      // 12 placements × 10 frames, each line wholly on the array.
      EXPECT_EQ(f.frames, kPlacements * 10);
    }
  }
  // The goal (p95 ≤ 2°) is met from 0.3 N (measured 8 mm: 1.44, 0.47, 0.09, 0.03°;
  // 15 mm: 1.76, 0.27, 0.12, 0.08°), each within 2× of its figure from 1 N.
  for (int k = 1; k < 5; ++k) {
    EXPECT_LE(f8[k].p95_deg, 2.0);
    EXPECT_LE(f15[k].p95_deg, 2.0);
  }
  EXPECT_LE(f8[2].p95_deg, 2 * 0.467);
  EXPECT_LE(f15[2].p95_deg, 2 * 0.274);
  // At 0.1 N the 15 mm line misses it (measured 4.03°), and not by the frames' noise:
  // without it, at the thresholds and the fit's noise floor the noise sets, 4.08°. The
  // fit's angle σ at that noise is above fit_max_angle_sigma_rad (0.2°), so the moments of
  // the region above the break threshold are taken, and they are cut: without the noise
  // and with nothing cut 0.84°.
  EXPECT_GT(f15[0].p95_deg, 2.0);
  EXPECT_LE(f15[0].p95_deg, 2 * 4.029);
  EXPECT_GT(f15[0].noiseless_p95_deg, 2.0);
  EXPECT_LT(f15[0].uncut_p95_deg, 0.5 * f15[0].p95_deg);
  // Taking the fit up to 2° of σ: 4.03 → 2.56° (0.1 N), 1.76 → 0.82° (0.3 N); 8 mm at
  // 0.1 N 2.19 → 1.25°. Not the default: on 4 mm-wide lines it admits fits that trade
  // the angle for the width (tactile_accuracy_test's 30 × 4 mm worst frame 6.5 → 9.9°).
  EXPECT_LT(f15[0].wide_gate_p95_deg, 0.75 * f15[0].p95_deg);
  EXPECT_LT(f15[1].wide_gate_p95_deg, 0.6 * f15[1].p95_deg);
  EXPECT_LT(f8[0].wide_gate_p95_deg, 0.75 * f8[0].p95_deg);
}

}  // namespace
}  // namespace vtp::sweep
