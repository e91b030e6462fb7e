// What bounds the centroid and force errors of the sweep's largest contacts on the
// oracle-calibrated default sensor (docs/accuracy.md: 15 mm interior contacts, centroid
// p95 0.057 pitch and force p95 3.5 % over 0.1–5 N, against the goals' 0.05 pitch and 2 %). The
// sweep's 15 mm cases — spheres (contact diameter), lines (15 mm wide, 30 mm long) and flat punches
// — at interior positions (random within ±20 mm of the middle, random sub-taxel offsets and line
// angles, a random start 5–60 s into the sensor's life) and at each of the sweep's forces, on
// sensor 1. Per frame, from the simulator's noiseless taxel forces:
//   noiseless = |centroid of the noiseless pressures above the break threshold − truth|
//               (what the pressure-weighted centroid gives without noise: the sampling of
//               the contact by the taxels and the threshold's cut)
//   sampled   = the same over every taxel (no cut): the taxels' sampling alone
//   noise     = σ·A·sqrt(Σ |x_i − x̄|²)/F   (the centroid's noise over the region, the 2-D
//               RMS, from the chain's own σ estimate)
//   grown     = the measured pressures' centroid over the region grown by one taxel (what
//               taking in the taxels below the cut would give)
// and for the force: the load on the taxels below the break threshold (truncation), the
// region's summed noise σ·A·sqrt(taxels)/F, and the measured pressures' sum over the
// grown region.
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

constexpr double kSizeM = 0.015;
constexpr int kPlacements = 8;  // per shape and force

struct Figures {
  int frames = 0;
  double error_p95 = 0, noiseless_p95 = 0, sampled_p95 = 0, noise_median = 0;  // pitch
  double grown_p95 = 0;                                                        // pitch
  // The force: |error| p95, the load below the break threshold p95, the region's noise
  // (1 σ) median, fractions of the true force.
  double force_p95 = 0, truncation_p95 = 0, force_noise_median = 0, grown_force_p95 = 0;
};

Figures MeasureLargeContacts(std::int64_t seed, double force_n) {
  const Condition oracle{"oracle", {}, 0, Calibration::kOracle};
  const TactileSimParams sensor = SensorParams(oracle, seed);
  CalibrationFit fit = TrueCalibrationFit(TactileSimModel(sensor).TrueCalibration());
  fit.max_coupled_pressure_pa = 50e3;  // as the sweep's oracle
  const CalibrationData cal = ToCalibrationData(fit);
  Random r(static_cast<std::uint64_t>(seed) * 53 + static_cast<std::uint64_t>(force_n * 100));
  std::vector<double> error, noiseless, sampled, noise, grown;
  std::vector<double> force_error, truncation, force_noise, grown_force;
  const double area = kPitch * kPitch;
  for (const IndenterShape shape :
       {IndenterShape::kSphere, IndenterShape::kLine, IndenterShape::kPunch}) {
    for (int placement = 0; placement < kPlacements; ++placement) {
      const IndenterContact c = InteriorContact(shape, force_n, r);
      const double t0 = 5 + 55 * r.Uniform();
      Chain chain(SizedFor(sensor, kSizeM, force_n), cal, false);
      chain.StepLoad(t0, c, 10, [&](const ContactSet& set, const ContactTruth::Contact& t) {
        const ContactSet::Contact* d = Nearest(set, t.x_m, t.y_m);
        if (d == nullptr || !(t.force_n > 0)) return;
        const double b = chain.features().break_threshold_pa();
        const std::span<const double> forces = chain.model().TaxelForces();
        const int cols = chain.pressure().cols;
        double sum = 0, sx = 0, sy = 0;
        for (std::size_t i = 0; i < forces.size(); ++i) {
          if (forces[i] / area < b) continue;
          const double x = static_cast<double>(static_cast<int>(i) % cols) * kPitch;
          const double y = static_cast<double>(static_cast<int>(i) / cols) * kPitch;
          sum += forces[i];
          sx += forces[i] * x;
          sy += forces[i] * y;
        }
        if (!(sum > 0)) return;
        const double x0 = sx / sum, y0 = sy / sum;
        double spread = 0;  // Σ |x_i − x̄|² over the region's taxels (m²)
        for (std::size_t i = 0; i < forces.size(); ++i) {
          if (forces[i] / area < b) continue;
          const double x = static_cast<double>(static_cast<int>(i) % cols) * kPitch;
          const double y = static_cast<double>(static_cast<int>(i) / cols) * kPitch;
          spread += (x - x0) * (x - x0) + (y - y0) * (y - y0);
        }
        // Every taxel's noiseless force (no cut), and the measured pressures over the
        // region grown by one taxel (8 neighbours).
        const int rows = chain.pressure().rows;
        double all = 0, ax = 0, ay = 0, grown_sum = 0, rx = 0, ry = 0;
        for (std::size_t i = 0; i < forces.size(); ++i) {
          const int col = static_cast<int>(i) % cols, row = static_cast<int>(i) / cols;
          all += forces[i];
          ax += forces[i] * col * kPitch;
          ay += forces[i] * row * kPitch;
          bool near = false;
          for (int dr = -1; dr <= 1 && !near; ++dr) {
            for (int dc = -1; dc <= 1 && !near; ++dc) {
              const int rr = row + dr, cc = col + dc;
              near = rr >= 0 && rr < rows && cc >= 0 && cc < cols &&
                     forces[static_cast<std::size_t>(rr * cols + cc)] / area >= b;
            }
          }
          if (!near) continue;
          const double pa = chain.pressure().at(row, col);
          grown_sum += pa;
          rx += pa * col * kPitch;
          ry += pa * row * kPitch;
        }
        sampled.push_back(std::hypot(ax / all - t.x_m, ay / all - t.y_m) / kPitch);
        grown.push_back(std::hypot(rx / grown_sum - t.x_m, ry / grown_sum - t.y_m) / kPitch);
        error.push_back(std::hypot(d->x_m - t.x_m, d->y_m - t.y_m) / kPitch);
        force_error.push_back(std::fabs(d->force_n - t.force_n) / t.force_n);
        truncation.push_back((all - sum) / t.force_n);
        grown_force.push_back(std::fabs(grown_sum * area - t.force_n) / t.force_n);
        force_noise.push_back(chain.features().noise_std_pa() * area * std::sqrt(d->taxels) /
                              t.force_n);
        noiseless.push_back(std::hypot(x0 - t.x_m, y0 - t.y_m) / kPitch);
        noise.push_back(chain.features().noise_std_pa() * area * std::sqrt(spread) / sum / kPitch);
      });
    }
  }
  return {static_cast<int>(error.size()), Quantile(error, 0.95),      Quantile(noiseless, 0.95),
          Quantile(sampled, 0.95),        Quantile(noise, 0.5),       Quantile(grown, 0.95),
          Quantile(force_error, 0.95),    Quantile(truncation, 0.95), Quantile(force_noise, 0.5),
          Quantile(grown_force, 0.95)};
}

TEST(LargeContact, AtLowForceTheThresholdsCutAndTheNoiseBoundCentroidAndForce) {
  std::vector<Figures> by_force;
  for (const double force_n : {0.1, 0.3, 1.0, 2.0, 5.0}) {
    by_force.push_back(MeasureLargeContacts(1, force_n));
    const Figures& f = by_force.back();
    std::printf(
        "[ measured ] 15 mm interior, %.1f N: centroid error p95 %.4f pitch, noiseless p95 "
        "%.4f pitch, all taxels noiseless p95 %.4f, noise (2-D RMS) median %.4f pitch, "
        "grown by one taxel p95 %.4f (%d frames)\n",
        force_n, f.error_p95, f.noiseless_p95, f.sampled_p95, f.noise_median, f.grown_p95,
        f.frames);
    std::printf(
        "[ measured ] 15 mm interior, %.1f N: force error p95 %.2f %%, load below the break "
        "threshold p95 %.2f %%, region noise 1 sigma median %.2f %%, grown by one taxel p95 "
        "%.2f %%\n",
        force_n, 100 * f.force_p95, 100 * f.truncation_p95, 100 * f.force_noise_median,
        100 * f.grown_force_p95);
  }
  // 3 shapes × 8 placements × 10 frames per force, none lost.
  for (const Figures& f : by_force) EXPECT_EQ(f.frames, 3 * kPlacements * 10);
  const Figures &light = by_force[0], &f03 = by_force[1], &f1 = by_force[2], &f2 = by_force[3],
                &f5 = by_force[4];
  // From 0.3 N the goal (p95 ≤ 0.05 pitch) is met (measured 0.031, 0.016, 0.016, 0.016);
  // from 2 N the taxels' sampling is all there is (0.0155 against 0.0146, 0.0156 / 0.0152).
  for (const Figures* f : {&f03, &f1, &f2, &f5}) EXPECT_LE(f->error_p95, 0.05);
  for (const Figures* f : {&f1, &f2, &f5}) EXPECT_LE(f->error_p95, 2 * 0.0163);
  for (const Figures* f : {&f2, &f5}) EXPECT_LE(f->error_p95, 1.1 * f->sampled_p95);
  // At 0.1 N it is not (measured 0.081): the threshold's cut of the rim taxels (noiseless
  // 0.055 against the sampling's 0.014) and the noise (2-D RMS 0.024 pitch).
  EXPECT_GT(light.error_p95, 0.05);
  EXPECT_LE(light.error_p95, 2 * 0.0809);
  EXPECT_GT(light.noiseless_p95, 3 * light.sampled_p95);
  EXPECT_GT(light.noise_median, 0.5 * 0.0237);
  EXPECT_LE(light.noise_median, 2 * 0.0237);
  // Taking in the taxels below the cut does not help: their noise outgrows the cut's bias
  // (measured 0.112 against 0.081 at 0.1 N, 0.043 against 0.031 at 0.3 N).
  EXPECT_GT(light.grown_p95, light.error_p95);
  EXPECT_GT(f03.grown_p95, f03.error_p95);
  // The force goal (p95 ≤ 2 %) is met from 0.3 N too (measured 1.35, 0.43, 0.27, 0.12 %).
  for (const Figures* f : {&f03, &f1, &f2, &f5}) EXPECT_LE(f->force_p95, 0.02);
  EXPECT_LE(f1.force_p95, 2 * 0.0043);
  // At 0.1 N it is not (6.50 %): the load below the break threshold is most of it
  // (5.95 %), the region's noise 1.77 % (1 σ); the grown region takes the load in and its
  // noise with it (5.37 %), still above the goal, and is worse from 0.3 N (1.69 %).
  EXPECT_GT(light.force_p95, 0.02);
  EXPECT_LE(light.force_p95, 2 * 0.0650);
  EXPECT_GT(light.truncation_p95, 0.5 * light.force_p95);
  EXPECT_LE(light.truncation_p95, 2 * 0.0595);
  EXPECT_GT(light.grown_force_p95, 0.02);
  EXPECT_GT(f03.grown_force_p95, f03.force_p95);
}

}  // namespace
}  // namespace vtp::sweep
