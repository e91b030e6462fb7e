// What bounds the force error of small, light contacts on the oracle-calibrated default
// sensor (docs/accuracy.md: force p95 4.2 % over the sweep, worst 48 %, the worst frames
// 2 mm contacts at edges and corners). The sweep's small cases — 2 and 4 mm spheres,
// lines (30 mm long) and punches at 0.1 and 0.3 N, interior, at the edge and in the
// corner (the last column, the first row) — on sensor 1, whose dead taxel (row 2,
// column 14) lies beside that corner, and on the same sensor without it. Per frame, from
// the simulator's noiseless taxel forces:
//   truncation = − Σ_{true p_i < b} F_i / F   (the load on taxels below the break threshold
//                                            b, which the contact's region cannot hold)
//   noise      = σ · A · sqrt(taxels) / F     (the region's summed noise, 1 σ)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>
#include <vector>

#include "stages/sim/calibration_fit_sim.h"
#include "stages/sim/random.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/calibration_fit.h"
#include "tests/testing/tactile_sweep.h"
#include "tests/testing/tactile_sweep_chain.h"

namespace vtp::sweep {
namespace {

struct Figures {
  int frames = 0;
  double error_p95 = 0, truncation_p95 = 0, noise_median = 0;  // fractions of the force
};

Figures MeasureSmallContacts(std::int64_t seed, bool dead_taxel) {
  const Condition oracle{"oracle", {}, 0, Calibration::kOracle};
  TactileSimParams sensor = SensorParams(oracle, seed);
  if (!dead_taxel) sensor.dead_taxels = 0;
  CalibrationFit fit = TrueCalibrationFit(TactileSimModel(sensor).TrueCalibration());
  fit.max_coupled_pressure_pa = 50e3;  // as the sweep's oracle
  const CalibrationData cal = ToCalibrationData(fit);
  Random r(static_cast<std::uint64_t>(seed) * 31 + 7);
  std::vector<double> error, truncation, noise;
  const double last = 15 * kPitch;
  for (const IndenterShape shape :
       {IndenterShape::kSphere, IndenterShape::kLine, IndenterShape::kPunch}) {
    for (const double size_m : {0.002, 0.004}) {
      for (const double force_n : {0.1, 0.3}) {
        for (int position = 0; position < 3; ++position) {
          IndenterContact c;
          c.shape = shape;
          c.force_n = force_n;
          c.x_m = 0.5 * last + (r.Uniform() - 0.5) * 0.04;
          c.y_m = 0.5 * last + (r.Uniform() - 0.5) * 0.04;
          if (position >= 1) c.x_m = last - r.Uniform() * kPitch;
          if (position >= 2) c.y_m = r.Uniform() * kPitch;
          c.orientation_rad = (r.Uniform() - 0.5) * std::numbers::pi;
          const double t0 = 5 + 55 * r.Uniform();
          Chain chain(SizedFor(sensor, size_m, force_n), cal, false);
          chain.StepLoad(t0, c, 10, [&](const ContactSet& set, const ContactTruth::Contact& t) {
            const double f = t.force_n;
            const ContactSet::Contact* d = Nearest(set, t.x_m, t.y_m);
            if (d == nullptr || !(f > 0)) return;
            const double b = chain.features().break_threshold_pa();
            double below = 0;
            for (const double taxel_n : chain.model().TaxelForces()) {
              if (taxel_n / (kPitch * kPitch) < b) below += taxel_n;
            }
            error.push_back(std::fabs(d->force_n - f) / f);
            truncation.push_back(below / f);
            noise.push_back(chain.features().noise_std_pa() * kPitch * kPitch *
                            std::sqrt(d->taxels) / f);
          });
        }
      }
    }
  }
  return {static_cast<int>(error.size()), Quantile(error, 0.95), Quantile(truncation, 0.95),
          Quantile(noise, 0.5)};
}

TEST(SmallContactForce, TheDeadTaxelsFillBoundsTheCornerCases) {
  const Figures with = MeasureSmallContacts(1, true);
  const Figures without = MeasureSmallContacts(1, false);
  for (const auto& [name, f] : {std::pair{"with its dead taxel", with}, {"without", without}}) {
    std::printf(
        "[ measured ] sensor 1 %-19s: |force error| p95 %.2f %%, load below the break "
        "threshold p95 %.2f %%, region noise 1 sigma median %.2f %% (%d frames)\n",
        name, 100 * f.error_p95, 100 * f.truncation_p95, 100 * f.noise_median, f.frames);
  }
  // 36 cases × 10 frames, none lost.
  EXPECT_EQ(with.frames, 360);
  EXPECT_EQ(without.frames, 360);
  // Measured 32.0 % against 3.68 %: the dead taxel's fill from its loaded neighbours, not
  // the threshold (1.45 %) or the noise (0.71 %), is what the corner cases read.
  EXPECT_GT(with.error_p95, 5 * without.error_p95);
  EXPECT_LE(without.error_p95, 2 * 0.0368);
  EXPECT_LE(without.truncation_p95, 2 * 0.0145);
  EXPECT_LE(without.noise_median, 2 * 0.0071);
}

}  // namespace
}  // namespace vtp::sweep
