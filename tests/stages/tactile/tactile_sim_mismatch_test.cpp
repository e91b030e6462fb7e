// TactileSim's model-mismatch non-idealities (stages/sim/tactile_mismatch.h), one at a
// time on an otherwise clean sensor, against their stated forms; their defaults leave the
// frames as they were; bad values are clear errors.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stages/sim/tactile_sim_model.h"
#include "tests/testing/expect_config_error.h"

namespace vtp {
namespace {

constexpr double kPitch = 0.005;

/// Every non-ideality off (not through `ideal`, so one can be turned on), no contact.
TactileSimParams Clean() {
  TactileSimParams p;
  p.motion = "none";
  p.SwitchOffNonidealities();
  return p;
}

/// Renders taxel forces (N) given per taxel at t_s; returns the raw counts.
std::vector<float> Raw(TactileSimModel& m, double t_s, const std::vector<double>& force_n) {
  TactileFrame f;
  m.RenderTaxelForces(t_s, force_n, f);
  return {f.values.begin(), f.values.begin() + f.size()};
}

std::vector<double> Uniform(const TactileSimParams& p, double pressure_pa) {
  return std::vector<double>(static_cast<std::size_t>(p.rows * p.cols),
                             pressure_pa * p.pitch_m * p.pitch_m);
}

/// A single loaded taxel (r, c) of `pressure_pa`.
std::vector<double> Single(const TactileSimParams& p, int r, int c, double pressure_pa) {
  std::vector<double> f(static_cast<std::size_t>(p.rows * p.cols), 0.0);
  f[static_cast<std::size_t>(r * p.cols + c)] = pressure_pa * p.pitch_m * p.pitch_m;
  return f;
}

double CountsPerPa(const TactileSimParams& p) { return p.counts_per_n * p.pitch_m * p.pitch_m; }

TEST(TactileSimMismatch, DefaultsAreOffAndRenderAsTheStatelessModel) {
  TactileSimParams p;  // every default non-ideality on, the mismatch ones off
  p.motion = "press_hold_release";
  TactileSimModel a(p), b(p);
  EXPECT_FALSE(a.TrueCalibration().mismatch.on);
  TactileFrame fa;
  ContactTruth truth;
  Random noise(Random(static_cast<std::uint64_t>(p.seed) + 0x632BE59BD9B4E019ULL).NextU64());
  std::vector<double> scratch(kMaxTaxels);
  for (const double t : {0.3, 0.5, 1.1}) {
    a.Render(t, fa, truth);
    // The same pressures through the pre-existing stateless forward function.
    std::vector<double> pressure(a.TaxelForces().begin(), a.TaxelForces().end());
    for (double& v : pressure) v /= p.pitch_m * p.pitch_m;
    std::vector<float> raw(pressure.size());
    RenderRawCounts(a.TrueCalibration(), pressure, t, noise, scratch, raw);
    for (std::size_t i = 0; i < raw.size(); ++i) ASSERT_EQ(fa.values[i], raw[i]) << i;
  }
}

TEST(TactileSimMismatch, SaturationShapesFollowTheirForms) {
  for (const char* shape : {"exponential", "rational", "tanh"}) {
    TactileSimParams p = Clean();
    p.saturation_pressure_pa = 50e3;
    p.mismatch.saturation_shape = shape;
    TactileSimModel m(p);
    for (const double pa : {5e3, 20e3, 35e3}) {
      const double x = pa / 50e3;
      const double r = std::string(shape) == "exponential" ? 50e3 * (1 - std::exp(-x))
                       : std::string(shape) == "rational"  ? pa / (1 + x)
                                                           : 50e3 * std::tanh(x);
      const std::vector<float> raw = Raw(m, 1, Uniform(p, pa));
      EXPECT_NEAR(raw[40], p.baseline_counts + CountsPerPa(p) * r, 0.5 + 1e-9) << shape << pa;
    }
  }
}

TEST(TactileSimMismatch, HysteresisReadsHighWhileUnloadingAndTrueOnceSettled) {
  TactileSimParams p = Clean();
  p.mismatch.hysteresis_ratio = 0.05;
  p.mismatch.hysteresis_tau_s = 0.5;
  TactileSimModel m(p);
  const double expected = p.baseline_counts + CountsPerPa(p) * 10e3;
  EXPECT_NEAR(Raw(m, 0.0, Uniform(p, 10e3))[7], expected, 0.5);  // loading: true
  Raw(m, 1.0, Uniform(p, 30e3));
  // Unloaded to 10 kPa 0.5 s later: memory 10k + 20k·e^-1, reading + 5 % of the excess.
  const double excess = 0.05 * 20e3 * std::exp(-1.0);
  EXPECT_NEAR(Raw(m, 1.5, Uniform(p, 10e3))[7], expected + CountsPerPa(p) * excess, 0.6);
  EXPECT_NEAR(Raw(m, 6.0, Uniform(p, 10e3))[7], expected, 0.5);  // settled
}

TEST(TactileSimMismatch, RandomWalkGrowsAsSqrtTime) {
  TactileSimParams p = Clean();
  p.baseline_counts = 2000;
  p.mismatch.drift_walk_counts_per_sqrt_s = 1.0;
  TactileSimModel m(p);
  const std::vector<double> zero = Uniform(p, 0);
  std::vector<float> raw;
  for (int k = 0; k <= 400; ++k) raw = Raw(m, k * 0.25, zero);  // 100 s
  double sq = 0;
  for (const float v : raw) sq += (v - 2000) * (v - 2000);
  const double sigma = std::sqrt(sq / static_cast<double>(raw.size()));
  EXPECT_NEAR(sigma, 10.0, 1.5);  // 1 count/√s × √100 s, over 256 taxels
}

TEST(TactileSimMismatch, SettlingDriftAndCommonModeTemperature) {
  TactileSimParams p = Clean();
  p.baseline_counts = 1000;
  p.mismatch.drift_settle_counts = 20;
  p.mismatch.drift_settle_tau_s = 10;
  TactileSimModel m(p);
  const auto& mc = m.TrueCalibration().mismatch;
  const std::vector<float> late = Raw(m, 100, Uniform(p, 0));
  for (int i = 0; i < 256; ++i) {
    const double a = mc.settle_counts[static_cast<std::size_t>(i)];
    ASSERT_GE(std::fabs(a), 10 - 1e-9);
    ASSERT_LE(std::fabs(a), 30 + 1e-9);
    EXPECT_NEAR(late[static_cast<std::size_t>(i)], 1000 + a * (1 - std::exp(-10.0)), 0.5);
  }
  TactileSimParams q = Clean();
  q.baseline_counts = 1000;
  q.mismatch.thermal_offset_counts = 8;
  q.mismatch.thermal_gain = 0.02;
  TactileSimModel t(q);
  const auto& tc = t.TrueCalibration().mismatch;
  for (const double ts : {10.0, 150.0, 400.0}) {
    const double temp = tc.Temperature(ts);
    const std::vector<float> raw = Raw(t, ts, Uniform(q, 10e3));
    const double expected = 1000 + 8 * temp + (1 + 0.02 * temp) * CountsPerPa(q) * 10e3;
    for (const float v : raw) ASSERT_NEAR(v, expected, 0.5) << ts;  // common to every taxel
  }
}

TEST(TactileSimMismatch, AreaSpreadChangesOnlyNonUniformLoads) {
  TactileSimParams p = Clean();
  p.mismatch.area_spread = 0.2;
  TactileSimModel m(p);
  const auto& mc = m.TrueCalibration().mismatch;
  const std::vector<float> uniform = Raw(m, 1, Uniform(p, 10e3));
  for (const float v : uniform) ASSERT_NEAR(v, p.baseline_counts + CountsPerPa(p) * 10e3, 0.5);
  // One loaded taxel: its Laplacian is −4P, so it reads P·(1 − (s² − 1)/6) (s ≤ 1: more).
  const std::vector<float> single = Raw(m, 2, Single(p, 5, 6, 10e3));
  const double s = mc.area_side[5 * 16 + 6];
  EXPECT_LT(s, 1);
  EXPECT_NEAR(single[5 * 16 + 6], p.baseline_counts + CountsPerPa(p) * 10e3 * (1 - (s * s - 1) / 6),
              0.5);
}

TEST(TactileSimMismatch, FarAndLongerOneSidedCrosstalk) {
  TactileSimParams p = Clean();
  p.mismatch.coupling_far_ratio = 0.01;
  p.scan_ghost_ratio = 0.04;
  p.mismatch.scan_ghost_decay = 0.5;
  TactileSimModel m(p);
  const double pa = 30e3, g = CountsPerPa(p), b = p.baseline_counts;
  const std::vector<float> raw = Raw(m, 1, Single(p, 8, 8, pa));
  const auto at = [&](int r, int c) { return raw[static_cast<std::size_t>(r * 16 + c)]; };
  EXPECT_NEAR(at(9, 9), b + g * 0.01 * pa, 0.5);                                     // diagonal
  EXPECT_NEAR(at(10, 8), b + g * 0.01 * std::pow(std::sqrt(2.0) / 2, 3) * pa, 0.5);  // d = 2
  EXPECT_NEAR(at(8, 9), b + g * 0.04 * pa, 0.5);  // the ghost, one back
  EXPECT_NEAR(at(8, 10), b + g * (0.04 * 0.5 + 0.01 * std::pow(std::sqrt(2.0) / 2, 3)) * pa,
              0.5);  // two back, and far
  EXPECT_NEAR(at(8, 6), b + g * 0.01 * std::pow(std::sqrt(2.0) / 2, 3) * pa, 0.5);  // no ghost
  EXPECT_NEAR(at(8, 12), b + g * 0.04 * 0.125 * pa, 0.5);  // four back: the last reached
  EXPECT_NEAR(at(8, 13), b, 0.5);  // beyond 3 pitches and 4 columns: nothing
}

TEST(TactileSimMismatch, LabPresetSetsEveryEffect) {
  TactileSimParams p;
  p.mismatch.nonideal = "lab";
  TactileSimModel m(p);
  const TactileMismatchParams lab = TactileMismatchParams::Lab();
  EXPECT_EQ(m.params().mismatch.saturation_shape, "tanh");
  EXPECT_EQ(m.params().mismatch.hysteresis_ratio, lab.hysteresis_ratio);
  EXPECT_EQ(m.params().scan_ghost_ratio, 0.02);
  EXPECT_TRUE(m.TrueCalibration().mismatch.on);
  p.ideal = true;  // still switches everything off
  EXPECT_FALSE(TactileSimModel(p).TrueCalibration().mismatch.on);
}

TEST(TactileSimMismatch, BadValuesAreClearErrors) {
  TactileSimParams p;
  p.mismatch.saturation_shape = "cubic";
  EXPECT_CONFIG_ERROR(TactileSimModel{p}, "saturation_shape", "exponential, rational, tanh");
  p = {};
  p.mismatch.nonideal = "field";
  EXPECT_CONFIG_ERROR(TactileSimModel{p}, "nonideal", "none, lab");
  p = {};
  p.mismatch.hysteresis_ratio = 0.7;
  EXPECT_CONFIG_ERROR(TactileSimModel{p}, "hysteresis_ratio", "in [0, 0.5]");
  p = {};
  p.mismatch.hysteresis_tau_s = 0;
  EXPECT_CONFIG_ERROR(TactileSimModel{p}, "hysteresis_tau_s", "> 0");
  p = {};
  p.coupling_ratio = 0.2;
  p.scan_ghost_ratio = 0.1;
  p.mismatch.scan_ghost_decay = 0.8;
  p.mismatch.coupling_far_ratio = 0.02;
  EXPECT_CONFIG_ERROR(TactileSimModel{p}, "coupling_far_ratio", "must stay below 1");
}

}  // namespace
}  // namespace vtp
