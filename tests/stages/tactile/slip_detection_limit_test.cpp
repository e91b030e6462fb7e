// Where slip detection meets the sensor's noise. The accuracy goal asks for a latency of at
// most 5 ms from the true onset for slips of 5 mm/s and faster, recall 0.99 and no false
// slip in a 60 s hold; docs/accuracy.md finds 0 of 20 slips at 5 mm/s within 5 ms. This
// test measures what the frames can tell in 5 ms, on the sweep's slip contact (an 8 mm
// sphere at 1.2 N, tactile_sweep.h) held still on the oracle-calibrated default sensor:
//  - the pressure centroid's noise per frame and ShearSlip's least-squares velocity noise
//    (checked against the white-noise model: slope σ = σ_x · sqrt(12 / (N (N² − 1))) / Δt);
//  - the Cramér–Rao bound of ANY unbiased position estimate from the taxels' readings,
//    σ_CRB = 1 / sqrt(Σ_i (∂p_i/∂x)² / σ_i²), with ∂p_i/∂x from the noiseless taxel
//    forces and σ_i each taxel's measured calibrated noise (the neighbours' correlation
//    after the crosstalk solve is neglected);
//  - from each, the slowest slip a detector can flag within 5 ms: at most n = 10 frames
//    of motion at 1.9 kHz (the first at the onset, the last 4.7 ms after it), whose
//    velocity's noise is the slope σ above with N = n. To raise no false slip over 10
//    sensors × 60 s (1.14 M frames) its threshold stands k = sqrt(2 ln 1.14e6) = 5.28 σ
//    above zero (the speed's magnitude is Rayleigh), and to find 99 % of the slips the
//    slip's speed must stand 2.33 σ above the threshold: v_min = (k + 2.33) σ_slope. A
//    ramp onset (the sweep's: speed reached in T = 20 ms) has moved only v t² / (2 T)
//    by then: the slope of those points is v (n − 1) Δt / (2 T), 8.4 times less than v.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <vector>

#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/shear_slip.h"
#include "tests/testing/tactile_sweep.h"
#include "tests/testing/tactile_sweep_chain.h"

namespace vtp::sweep {
namespace {

constexpr double kForceN = 1.2, kRadiusM = 0.004;  // the sweep's slip contact
constexpr double kPressS = 0.1, kSettleS = 0.3;    // pressed over 0.1 s, measured from 0.3 s
constexpr int kHoldFrames = 3800;                  // 2 s at 1.9 kHz
constexpr double kLatencyS = 0.005;                // the goal's latency
constexpr double kRampOnsetS = 0.020;              // the sweep's ramp onset
constexpr double kGoalSpeedMS = 0.005;             // the goal's slowest slip
constexpr double kHoldFramesOverSweep = 10 * 60 * kRateHz;
constexpr double kRecallZ = 2.33;  // one-sided normal quantile of 0.99

struct HoldNoise {
  double centroid_sd_m = 0;    ///< per axis, about the hold's mean
  double velocity_sd_m_s = 0;  ///< ShearSlip's 16-frame velocity, per axis
  double crb_sd_m = 0;         ///< Cramér–Rao bound of a position from the taxels, per axis
  int frames = 0;
};

std::int64_t Ns(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

double Variance(const std::vector<double>& v) {
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return ss / static_cast<double>(v.size() - 1);
}

/// The noiseless taxel forces of the contact at (x, y) (N, row-major).
std::vector<double> TaxelForces(TactileSimModel& model, double t_s, double x_m, double y_m) {
  IndenterContact c;
  c.shape = IndenterShape::kSphere;
  c.force_n = kForceN;
  c.x_m = x_m;
  c.y_m = y_m;
  TactileFrame frame;
  ContactTruth truth;
  model.RenderContacts(t_s, std::span<const IndenterContact>(&c, 1), frame, truth);
  const auto f = model.TaxelForces();
  return {f.begin(), f.end()};
}

HoldNoise MeasureHold(std::int64_t seed, double x0_m, double y0_m) {
  const Condition oracle{"oracle", {}, 0, Calibration::kOracle};
  TactileSimParams p = SensorParams(oracle, seed);
  p.peak_force_n = kForceN;
  p.contact_radius_m = kRadiusM;
  Chain chain(p, Calibrate(oracle, seed, ""), false);
  const double t0 = 5;
  chain.Prime(t0);
  ShearSlipParams sp;
  sp.touch_force_n = 0.5;
  sp.over_force_n = 1.8;
  ShearSlipTracker tracker(sp);

  const int taxels = p.rows * p.cols;
  std::vector<double> xs, ys, vxs, vys, sum(taxels), sum_sq(taxels);
  const int settle = static_cast<int>(kSettleS * kRateHz);
  for (int k = 0; k < settle + kHoldFrames; ++k) {
    const double t = k / kRateHz;
    IndenterContact c;
    c.shape = IndenterShape::kSphere;
    c.force_n = kForceN * std::min(1.0, (t + 1 / kRateHz) / kPressS);
    c.x_m = x0_m;
    c.y_m = y0_m;
    ContactSet set, tracked;
    EXPECT_TRUE(chain.Step(t0 + t, std::span<const IndenterContact>(&c, 1), set));
    ShearSlipEventBuffer events;
    EXPECT_EQ(tracker.Update(set, Ns(t0 + t), tracked, events), ShearSlipTracker::Result::kOk);
    if (k < settle) continue;
    EXPECT_EQ(set.count, 1) << "t = " << t;
    if (set.count != 1) continue;
    xs.push_back(set.contacts[0].x_m);
    ys.push_back(set.contacts[0].y_m);
    vxs.push_back(tracked.contacts[0].velocity_x_m_s);
    vys.push_back(tracked.contacts[0].velocity_y_m_s);
    for (int i = 0; i < taxels; ++i) {
      const double v = chain.pressure().values[static_cast<std::size_t>(i)];
      sum[static_cast<std::size_t>(i)] += v;
      sum_sq[static_cast<std::size_t>(i)] += v * v;
    }
  }
  HoldNoise out;
  out.frames = static_cast<int>(xs.size());
  if (out.frames < 2) return out;
  out.centroid_sd_m = std::sqrt(0.5 * (Variance(xs) + Variance(ys)));
  out.velocity_sd_m_s = std::sqrt(0.5 * (Variance(vxs) + Variance(vys)));

  // Fisher information of the position, from the noiseless forces' slope on a second
  // model (the chain's own keeps its noise stream), in the chain's calibrated units.
  TactileSimModel ideal(p);
  constexpr double kStepM = 1e-5;
  const double t_s = t0 + kSettleS;
  const auto fx_plus = TaxelForces(ideal, t_s, x0_m + kStepM, y0_m);
  const auto fx_minus = TaxelForces(ideal, t_s, x0_m - kStepM, y0_m);
  const auto fy_plus = TaxelForces(ideal, t_s, x0_m, y0_m + kStepM);
  const auto fy_minus = TaxelForces(ideal, t_s, x0_m, y0_m - kStepM);
  const auto f0 = TaxelForces(ideal, t_s, x0_m, y0_m);
  double mean_pressure = 0, force = 0;
  for (int i = 0; i < taxels; ++i) {
    mean_pressure += sum[static_cast<std::size_t>(i)] / out.frames;
    force += f0[static_cast<std::size_t>(i)];
  }
  const double pa_per_n = mean_pressure / force;  // the calibration's taxel area, measured
  double fisher_x = 0, fisher_y = 0;
  for (int i = 0; i < taxels; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const double mean = sum[u] / out.frames;
    const double var = (sum_sq[u] - out.frames * mean * mean) / (out.frames - 1);
    if (!(var > 0)) continue;  // a dead taxel reads a constant: no information
    const double dx = pa_per_n * (fx_plus[u] - fx_minus[u]) / (2 * kStepM);
    const double dy = pa_per_n * (fy_plus[u] - fy_minus[u]) / (2 * kStepM);
    fisher_x += dx * dx / var;
    fisher_y += dy * dy / var;
  }
  out.crb_sd_m = std::sqrt(0.5 * (1 / fisher_x + 1 / fisher_y));
  return out;
}

/// A least-squares slope's σ over `n` frames per unit of the positions' σ (1/s).
double SlopeSdPerPositionSd(int n) {
  return std::sqrt(12.0 / (n * (n * static_cast<double>(n) - 1))) * kRateHz;
}

TEST(SlipDetectionLimit, FiveMillisecondsOfFramesBoundTheSlowestSlipFound) {
  const int n = static_cast<int>(kLatencyS * kRateHz) + 1;  // frames of motion within 5 ms
  ASSERT_EQ(n, 10);
  const double k = std::sqrt(2 * std::log(kHoldFramesOverSweep)) + kRecallZ;
  const double ramp_factor = 2 * kRampOnsetS * kRateHz / (n - 1);  // 8.4
  const double mid = 7.5 * kPitch;
  const struct {
    std::int64_t seed;
    double x_m, y_m;
  } holds[] = {{1, mid + 0.0011, mid - 0.0007},
               {2, mid - 0.0023, mid + 0.0019},
               {3, mid + 0.0004, mid + 0.0026}};
  double slowest_ramp_crb = 1, slowest_step_centroid = 1;
  for (const auto& h : holds) {
    const HoldNoise noise = MeasureHold(h.seed, h.x_m, h.y_m);
    ASSERT_EQ(noise.frames, kHoldFrames) << "seed " << h.seed;
    // ShearSlip's velocity follows the white-noise model of its 16-frame slope.
    const double model =
        noise.centroid_sd_m * SlopeSdPerPositionSd(ShearSlipParams{}.velocity_frames);
    const double v_step_centroid = k * noise.centroid_sd_m * SlopeSdPerPositionSd(n);
    const double v_step_crb = k * noise.crb_sd_m * SlopeSdPerPositionSd(n);
    std::printf(
        "[ measured ] seed %lld: centroid sd %.2f um, CRB %.2f um (%.2fx); velocity sd %.3f "
        "mm/s (white-noise model %.3f); slowest slip found within 5 ms (recall 0.99, no false "
        "slip): step %.1f mm/s (centroid) / %.1f (CRB), ramp %.1f / %.1f\n",
        static_cast<long long>(h.seed), noise.centroid_sd_m * 1e6, noise.crb_sd_m * 1e6,
        noise.centroid_sd_m / noise.crb_sd_m, noise.velocity_sd_m_s * 1e3, model * 1e3,
        v_step_centroid * 1e3, v_step_crb * 1e3, v_step_centroid * ramp_factor * 1e3,
        v_step_crb * ramp_factor * 1e3);
    EXPECT_NEAR(noise.velocity_sd_m_s / model, 1.0, 0.3) << "seed " << h.seed;
    EXPECT_LT(noise.crb_sd_m, noise.centroid_sd_m) << "seed " << h.seed;
    // The published figures (docs/accuracy.md: centroid 3.4–5.0 µm, CRB 2.9–3.5 µm), 2×.
    EXPECT_LT(noise.centroid_sd_m, 10e-6) << "seed " << h.seed;
    EXPECT_GT(noise.crb_sd_m, 1.45e-6) << "seed " << h.seed;
    slowest_ramp_crb = std::min(slowest_ramp_crb, v_step_crb * ramp_factor);
    slowest_step_centroid = std::min(slowest_step_centroid, v_step_centroid);
  }
  // No unbiased estimate from these frames finds 5 mm/s ramp onsets within 5 ms at recall
  // 0.99 without false slips in the holds; the pressure centroid cannot find even 5 mm/s
  // steps so.
  EXPECT_GT(slowest_ramp_crb, kGoalSpeedMS);
  EXPECT_GT(slowest_step_centroid, kGoalSpeedMS);
}

}  // namespace
}  // namespace vtp::sweep
