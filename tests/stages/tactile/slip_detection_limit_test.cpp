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
//  - from each, the slowest slip ANY detector can flag within 5 ms: it has at most n = 10
//    frames of motion at 1.9 kHz (the first at the onset, the last 4.7 ms after it), and
//    at best knows where the contact stood (averaged over the stick phase) and when and
//    how the slide began — a matched filter, x_j = v j Δt for a step, v (j Δt)² / (2 T)
//    for a ramp to speed in T = 20 ms (the sweep's), j = 0..n−1 — whose signal-to-noise
//    ratio is v Δt sqrt(Σ j²) / σ for a step and v Δt² sqrt(Σ j⁴) / (2 T σ) for a ramp.
//    To raise no false slip over 10 sensors × 60 s (1.14 M frames) its threshold must
//    stand sqrt(2 ln 1.14e6) = 5.28 above zero, and to find 99 % of slips the slip must
//    stand 2.33 more: v_min = 7.61 σ / (Δt sqrt(Σ j²)) and 7.61 σ 2 T / (Δt² sqrt(Σ j⁴)).
//    Real detectors do worse (the onset is unknown); none can do better.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>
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
  double centroid_sd_m = 0;     ///< per axis, about the hold's mean
  double centroid_d2_sd_m = 0;  ///< per axis, from second differences (blind to drift)
  double crb_d2_sd_m = 0;       ///< the CRB with each taxel's noise from second differences
  double velocity_sd_m_s = 0;   ///< ShearSlip's 16-frame velocity, per axis
  double crb_sd_m = 0;          ///< Cramér–Rao bound of a position from the taxels, per axis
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

/// Σ (x_k − 2 x_(k−1) + x_(k−2))² / (6 (n − 2)): white noise's variance, blind to drift.
double SecondDifferenceVariance(const std::vector<double>& v) {
  double ss = 0;
  for (std::size_t k = 2; k < v.size(); ++k) {
    const double d = v[k] - 2 * v[k - 1] + v[k - 2];
    ss += d * d;
  }
  return ss / (6 * static_cast<double>(v.size() - 2));
}

/// The sweep's slip contact held still on sensor `seed` under `c` (calibrated in
/// `work_dir`), its centroid above the make threshold when `above_make`.
HoldNoise MeasureHold(const Condition& c, const std::string& work_dir, bool above_make,
                      std::int64_t seed, double x0_m, double y0_m) {
  TactileSimParams p = SensorParams(c, seed);
  p.peak_force_n = kForceN;
  p.contact_radius_m = kRadiusM;
  Chain chain(p, Calibrate(c, seed, work_dir), false, false, above_make);
  const double t0 = 5;
  chain.Prime(t0);
  ShearSlipParams sp;
  sp.touch_force_n = 0.5;
  sp.over_force_n = 1.8;
  ShearSlipTracker tracker(sp);

  const int taxels = p.rows * p.cols;
  std::vector<double> xs, ys, vxs, vys, sum(taxels), sum_sq(taxels), d2_sq(taxels);
  std::vector<double> last1(taxels), last2(taxels);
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
      const auto u = static_cast<std::size_t>(i);
      if (xs.size() >= 3) d2_sq[u] += (v - 2 * last1[u] + last2[u]) * (v - 2 * last1[u] + last2[u]);
      last2[u] = last1[u];
      last1[u] = v;
    }
  }
  HoldNoise out;
  out.frames = static_cast<int>(xs.size());
  if (out.frames < 2) return out;
  out.centroid_sd_m = std::sqrt(0.5 * (Variance(xs) + Variance(ys)));
  out.velocity_sd_m_s = std::sqrt(0.5 * (Variance(vxs) + Variance(vys)));
  out.centroid_d2_sd_m =
      std::sqrt(0.5 * (SecondDifferenceVariance(xs) + SecondDifferenceVariance(ys)));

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
  double fisher_x = 0, fisher_y = 0, fisher_d2_x = 0, fisher_d2_y = 0;
  for (int i = 0; i < taxels; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const double mean = sum[u] / out.frames;
    const double var = (sum_sq[u] - out.frames * mean * mean) / (out.frames - 1);
    const double var_d2 = d2_sq[u] / (6.0 * (out.frames - 2));
    if (!(var > 0) || !(var_d2 > 0)) continue;  // a dead taxel reads a constant
    const double dx = pa_per_n * (fx_plus[u] - fx_minus[u]) / (2 * kStepM);
    const double dy = pa_per_n * (fy_plus[u] - fy_minus[u]) / (2 * kStepM);
    fisher_x += dx * dx / var;
    fisher_y += dy * dy / var;
    fisher_d2_x += dx * dx / var_d2;
    fisher_d2_y += dy * dy / var_d2;
  }
  out.crb_sd_m = std::sqrt(0.5 * (1 / fisher_x + 1 / fisher_y));
  out.crb_d2_sd_m = std::sqrt(0.5 * (1 / fisher_d2_x + 1 / fisher_d2_y));
  return out;
}

/// A least-squares slope's σ over `n` frames per unit of the positions' σ (1/s).
double SlopeSdPerPositionSd(int n) {
  return std::sqrt(12.0 / (n * (n * static_cast<double>(n) - 1))) * kRateHz;
}

/// Σ_{j=0}^{n−1} j^power.
double PowerSum(int n, int power) {
  double sum = 0;
  for (int j = 0; j < n; ++j) sum += std::pow(j, power);
  return sum;
}

const Condition kOracle{"oracle", {}, 0, Calibration::kOracle};

/// The three holds' sensors and positions.
struct HoldAt {
  std::int64_t seed;
  double x_m, y_m;
};
constexpr double kMid = 7.5 * kPitch;
constexpr HoldAt kHolds[] = {{1, kMid + 0.0011, kMid - 0.0007},
                             {2, kMid - 0.0023, kMid + 0.0019},
                             {3, kMid + 0.0004, kMid + 0.0026}};

TEST(SlipDetectionLimit, FiveMillisecondsOfFramesBoundTheSlowestSlipFound) {
  const int n = static_cast<int>(kLatencyS * kRateHz) + 1;  // frames of motion within 5 ms
  ASSERT_EQ(n, 10);
  const double k = std::sqrt(2 * std::log(kHoldFramesOverSweep)) + kRecallZ;
  const double dt = 1 / kRateHz;
  // v_min per unit of the position noise σ (1/s), step and ramp (see the file comment).
  const double step_per_sigma = k / (dt * std::sqrt(PowerSum(n, 2)));
  const double ramp_per_sigma = k * 2 * kRampOnsetS / (dt * dt * std::sqrt(PowerSum(n, 4)));
  double slowest_ramp = 1, fastest_step = 0;
  for (const HoldAt& h : kHolds) {
    const HoldNoise noise = MeasureHold(kOracle, "", false, h.seed, h.x_m, h.y_m);
    ASSERT_EQ(noise.frames, kHoldFrames) << "seed " << h.seed;
    // ShearSlip's velocity follows the white-noise model of its 16-frame slope.
    const double model =
        noise.centroid_sd_m * SlopeSdPerPositionSd(ShearSlipParams{}.velocity_frames);
    std::printf(
        "[ measured ] seed %lld: centroid sd %.2f um, CRB %.2f um (%.2fx); velocity sd %.3f "
        "mm/s (white-noise model %.3f); slowest slip any detector finds within 5 ms (recall "
        "0.99, no false slip): step %.2f mm/s (centroid) / %.2f (CRB), ramp %.1f / %.1f\n",
        static_cast<long long>(h.seed), noise.centroid_sd_m * 1e6, noise.crb_sd_m * 1e6,
        noise.centroid_sd_m / noise.crb_sd_m, noise.velocity_sd_m_s * 1e3, model * 1e3,
        step_per_sigma * noise.centroid_sd_m * 1e3, step_per_sigma * noise.crb_sd_m * 1e3,
        ramp_per_sigma * noise.centroid_sd_m * 1e3, ramp_per_sigma * noise.crb_sd_m * 1e3);
    EXPECT_NEAR(noise.velocity_sd_m_s / model, 1.0, 0.3) << "seed " << h.seed;
    EXPECT_LT(noise.crb_sd_m, noise.centroid_sd_m) << "seed " << h.seed;
    // The published figures (docs/accuracy.md: centroid 3.4–5.0 µm, CRB 2.9–3.5 µm), 2×.
    EXPECT_LT(noise.centroid_sd_m, 10e-6) << "seed " << h.seed;
    EXPECT_GT(noise.crb_sd_m, 1.45e-6) << "seed " << h.seed;
    slowest_ramp = std::min(slowest_ramp, ramp_per_sigma * noise.crb_sd_m);
    fastest_step = std::max(fastest_step, step_per_sigma * noise.centroid_sd_m);
  }
  // No detector finds 5 mm/s ramp onsets within 5 ms at recall 0.99 without false slips;
  // 5 mm/s steps are within reach even of the pressure centroid (SlipSignificance's
  // test and the sweep's noise-scaled column show a detector that does).
  EXPECT_GT(slowest_ramp, kGoalSpeedMS);
  EXPECT_LT(fastest_step, kGoalSpeedMS);
}

// The same on the lab preset's mismatched sensor calibrated with the crosstalk kernel, the
// centroid above the make threshold (the noise-scaled slip test's pair), against the
// oracle at the same holds: the noise per frame the detector scales by (second
// differences, blind to the drift) and the slowest 5 ms step any detector finds.
TEST(SlipDetectionLimit, OnTheMismatchedSensorTheNoiseRaisesTheSlowestStepFound) {
  const int n = static_cast<int>(kLatencyS * kRateHz) + 1;
  const double k = std::sqrt(2 * std::log(kHoldFramesOverSweep)) + kRecallZ;
  const double step_per_sigma = k / ((1 / kRateHz) * std::sqrt(PowerSum(n, 2)));
  const WorkDirectory dir("vtp_slip_detection_limit");
  const Condition lab = KernelConditions()[0];
  for (const HoldAt& h : {kHolds[0], kHolds[1]}) {  // two: each kernel fit takes seconds
    const HoldNoise oracle = MeasureHold(kOracle, "", true, h.seed, h.x_m, h.y_m);
    const HoldNoise mismatch = MeasureHold(lab, dir.path(), true, h.seed, h.x_m, h.y_m);
    ASSERT_EQ(mismatch.frames, kHoldFrames) << "seed " << h.seed;
    std::printf(
        "[ measured ] seed %lld, centroid above the make: noise per frame (second differences) "
        "oracle %.2f um, mismatch+kernel %.2f um (about the mean %.2f um); CRB oracle %.2f, "
        "mismatch+kernel %.2f um; slowest step found within 5 ms: oracle %.2f / %.2f (CRB) "
        "mm/s, mismatch+kernel %.2f / %.2f mm/s\n",
        static_cast<long long>(h.seed), oracle.centroid_d2_sd_m * 1e6,
        mismatch.centroid_d2_sd_m * 1e6, mismatch.centroid_sd_m * 1e6, oracle.crb_d2_sd_m * 1e6,
        mismatch.crb_d2_sd_m * 1e6, step_per_sigma * oracle.centroid_d2_sd_m * 1e3,
        step_per_sigma * oracle.crb_d2_sd_m * 1e3, step_per_sigma * mismatch.centroid_d2_sd_m * 1e3,
        step_per_sigma * mismatch.crb_d2_sd_m * 1e3);
    // The mismatched sensor's centroid is noisier per frame (measured 1.13–1.56× the
    // oracle's at these holds: 4.40, 4.98 against 2.82, 4.41 µm), yet 5 mm/s steps stay
    // within what 5 ms of its frames can show (3.77, 4.26 mm/s from the centroid).
    EXPECT_GT(mismatch.centroid_d2_sd_m, oracle.centroid_d2_sd_m) << "seed " << h.seed;
    EXPECT_LT(mismatch.centroid_d2_sd_m, 10e-6) << "seed " << h.seed;
    EXPECT_LT(step_per_sigma * mismatch.centroid_d2_sd_m, kGoalSpeedMS) << "seed " << h.seed;
    EXPECT_LT(step_per_sigma * mismatch.crb_d2_sd_m, step_per_sigma * mismatch.centroid_d2_sd_m);
  }
}

}  // namespace
}  // namespace vtp::sweep
