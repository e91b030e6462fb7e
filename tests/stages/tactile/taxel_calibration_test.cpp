#include "stages/tactile/taxel_calibration.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <random>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/builtin_catalog.h"
#include "stages/tactile/calibration_core.h"
#include "stages/tactile/calibration_fit.h"
#include "stages/tactile/contact_blob.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"
#include "tests/testing/temp_path.h"

// Counts every malloc/calloc/realloc of the process (CHOLMOD's included) so that a test can
// check that calibrating a frame allocates nothing. Not under sanitizers, which own malloc.
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define VTP_COUNTS_ALLOCATIONS 1
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
}
#endif

namespace vtp {
namespace {

constexpr double kDt = 1e-3;  // 1 kHz frames

/// A rows × cols array: per-taxel offsets around 100 counts, Gaussian noise, 12-bit ADC.
class FakeArray {
 public:
  FakeArray(int rows, int cols, double noise_counts, unsigned seed = 1)
      : rows_(rows),
        cols_(cols),
        noise_(noise_counts),
        rng_(seed),
        offset_(static_cast<std::size_t>(rows * cols)),
        load_(static_cast<std::size_t>(rows * cols), 0.0),
        raw_(static_cast<std::size_t>(rows * cols)) {
    std::uniform_real_distribution<double> spread(80, 120);
    for (double& o : offset_) o = spread(rng_);
  }
  /// Load in counts on each taxel (on top of the offset).
  std::vector<double>& load() { return load_; }
  void Drift(double counts) {
    for (double& o : offset_) o += counts;
  }
  const std::vector<float>& Read() {
    std::normal_distribution<double> noise(0, noise_ > 0 ? noise_ : 1);
    for (std::size_t i = 0; i < raw_.size(); ++i) {
      const double v = offset_[i] + load_[i] + (noise_ > 0 ? noise(rng_) : 0.0);
      raw_[i] = static_cast<float>(std::clamp(std::round(v), 0.0, 4095.0));
    }
    return raw_;
  }
  double offset(int i) const { return offset_[static_cast<std::size_t>(i)]; }
  int index(int r, int c) const { return r * cols_ + c; }

 private:
  int rows_, cols_;
  double noise_;
  std::mt19937 rng_;
  std::vector<double> offset_, load_;
  std::vector<float> raw_;
};

TaxelCalibratorOptions Options(int tare_frames, double drift_tau_s) {
  TaxelCalibratorOptions o;
  o.tare_frames = tare_frames;
  o.drift_tau_s = drift_tau_s;
  return o;
}

void Tare(TaxelCalibrator& cal, FakeArray& array, std::vector<float>& out, int frames) {
  for (int k = 0; k < frames; ++k) {
    ASSERT_EQ(cal.Calibrate(array.Read(), kDt, out), CalibrationStatus::kTaring);
  }
}

TEST(TaxelCalibrator, TareRemovesOffsetsAndMeasuresNoise) {
  FakeArray array(16, 16, 2.0);
  TaxelCalibrator cal(IdentityCalibration(16, 16), Options(100, 0));
  std::vector<float> out(256);
  Tare(cal, array, out, 100);
  ASSERT_TRUE(cal.tared());
  ASSERT_EQ(cal.Calibrate(array.Read(), kDt, out), CalibrationStatus::kCalibrated);
  double mean = 0;
  for (int i = 0; i < 256; ++i) {
    EXPECT_NEAR(cal.baseline_counts()[static_cast<std::size_t>(i)], array.offset(i), 1.0);
    EXPECT_NEAR(cal.noise_counts()[static_cast<std::size_t>(i)], 2.0, 0.6);
    EXPECT_LT(std::abs(out[static_cast<std::size_t>(i)]), 12);
    mean += out[static_cast<std::size_t>(i)] / 256.0;
  }
  EXPECT_NEAR(mean, 0, 0.5);
  EXPECT_TRUE(cal.dead_taxels().empty());
}

TEST(TaxelCalibrator, AppliesGainOffsetAndCurve) {
  CalibrationData data = IdentityCalibration(2, 2);
  data.gain_pa_per_count = {10, 20, -5, 0.5};
  data.offset_counts = {100, 200, 4000, 0};
  TaxelCalibratorOptions o = Options(0, 0);  // no tare: the file's offsets are the baseline
  TaxelCalibrator cal(data, o);
  const std::vector<float> raw = {150, 210, 3900, 64};
  std::vector<float> out(4);
  ASSERT_EQ(cal.Calibrate(raw, kDt, out), CalibrationStatus::kCalibrated);
  EXPECT_FLOAT_EQ(out[0], 500);
  EXPECT_FLOAT_EQ(out[1], 200);
  EXPECT_FLOAT_EQ(out[2], 500);  // negative gain: counts fall under load
  EXPECT_FLOAT_EQ(out[3], 32);

  data.pwl = {PiecewiseLinear({0, 500, 1000}, {0, 1000, 1500})};
  TaxelCalibrator curved(data, o);
  ASSERT_EQ(curved.Calibrate(raw, kDt, out), CalibrationStatus::kCalibrated);
  EXPECT_FLOAT_EQ(out[0], 1000);  // pwl(10·50)
  EXPECT_FLOAT_EQ(out[1], 400);   // pwl(20·10)
  EXPECT_FLOAT_EQ(out[3], 64);    // pwl(0.5·64)
}

TEST(TaxelCalibrator, FollowsSlowDriftWhenUnloaded) {
  FakeArray array(16, 16, 2.0);
  TaxelCalibrator follower(IdentityCalibration(16, 16), Options(100, 2.0));
  TaxelCalibrator fixed(IdentityCalibration(16, 16), Options(100, 0));
  std::vector<float> out(256), out_fixed(256);
  for (int k = 0; k < 100; ++k) {
    const auto& raw = array.Read();
    follower.Calibrate(raw, kDt, out);
    fixed.Calibrate(raw, kDt, out_fixed);
  }
  // 20 s of drift at 1 count/s = 10τ: the level-and-rate follower does not lag (a
  // first-order one would by rate·τ = 2 counts for ever).
  double mean = 0, mean_fixed = 0;
  for (int k = 0; k < 20000; ++k) {
    array.Drift(1.0 * kDt);
    const auto& raw = array.Read();
    ASSERT_EQ(follower.Calibrate(raw, kDt, out), CalibrationStatus::kCalibrated);
    fixed.Calibrate(raw, kDt, out_fixed);
  }
  for (int i = 0; i < 256; ++i) {
    mean += out[static_cast<std::size_t>(i)] / 256.0;
    mean_fixed += out_fixed[static_cast<std::size_t>(i)] / 256.0;
  }
  EXPECT_NEAR(mean, 0.0, 0.3);
  EXPECT_NEAR(mean_fixed, 20.0, 1.0);
  for (const double rate : follower.drift_rate_counts_per_s()) EXPECT_NEAR(rate, 1.0, 0.1);
}

TEST(TaxelCalibrator, RimDriftNextToAHeldContactIsRemoved) {
  // A 4 × 4 press of 300 counts held for 20 s = 10τ from just after the tare (no drift
  // rate learned yet). The unloaded taxels round it are held too (they are next to the
  // contact) but drift at ±1 count/s; without the rim's drift fit they would read ±20
  // counts at the end, above the 5σ contact threshold, and the contact would grow.
  FakeArray array(16, 16, 2.0);
  TaxelCalibrator cal(IdentityCalibration(16, 16), Options(100, 2.0));
  std::vector<float> out(256);
  Tare(cal, array, out, 100);
  const auto core = [](int r, int c) { return r >= 6 && r <= 9 && c >= 6 && c <= 9; };
  const auto rim = [&](int r, int c) {
    return r >= 5 && r <= 10 && c >= 5 && c <= 10 && !core(r, c);
  };
  for (int r = 0; r < 16; ++r) {
    for (int c = 0; c < 16; ++c) {
      if (core(r, c)) array.load()[static_cast<std::size_t>(array.index(r, c))] = 300;
    }
  }
  std::vector<double> sum(256, 0);
  const int frames = 20000, last = 500;
  for (int k = 0; k < frames; ++k) {
    for (int r = 0; r < 16; ++r) {
      for (int c = 0; c < 16; ++c) {
        if (rim(r, c))
          array.load()[static_cast<std::size_t>(array.index(r, c))] += ((r + c) % 2 ? 1 : -1) * kDt;
      }
    }
    ASSERT_EQ(cal.Calibrate(array.Read(), kDt, out), CalibrationStatus::kCalibrated);
    if (k >= frames - last) {
      for (int i = 0; i < 256; ++i)
        sum[static_cast<std::size_t>(i)] += out[static_cast<std::size_t>(i)];
    }
  }
  EXPECT_EQ(cal.last_report().in_contact, 16);
  for (int r = 0; r < 16; ++r) {
    for (int c = 0; c < 16; ++c) {
      const std::size_t i = static_cast<std::size_t>(array.index(r, c));
      const double expected = core(r, c) ? 300 : 0;
      EXPECT_NEAR(sum[i] / last, expected, 0.02 * expected + 2) << "taxel " << r << ", " << c;
      if (rim(r, c)) {
        EXPECT_EQ(cal.frozen()[i], 1) << "taxel " << r << ", " << c;
      }
    }
  }
}

TEST(TaxelCalibrator, PersistentContactIsNotTaredAway) {
  FakeArray array(16, 16, 2.0);
  TaxelCalibrator cal(IdentityCalibration(16, 16), Options(100, 2.0));
  std::vector<float> out(256);
  Tare(cal, array, out, 100);
  // A 4 × 4 press of 300 counts with a faint 6-count rim (below the 5σ threshold) held for
  // 10 s = 5τ: a follower that did not freeze would keep under 1 % of it.
  for (int r = 5; r <= 10; ++r) {
    for (int c = 5; c <= 10; ++c) {
      const bool core = r >= 6 && r <= 9 && c >= 6 && c <= 9;
      array.load()[static_cast<std::size_t>(array.index(r, c))] = core ? 300 : 6;
    }
  }
  std::vector<double> sum(256, 0);
  const int frames = 10000, last = 500;
  for (int k = 0; k < frames; ++k) {
    ASSERT_EQ(cal.Calibrate(array.Read(), kDt, out), CalibrationStatus::kCalibrated);
    if (k >= frames - last) {
      for (int i = 0; i < 256; ++i)
        sum[static_cast<std::size_t>(i)] += out[static_cast<std::size_t>(i)];
    }
  }
  EXPECT_GE(cal.last_report().in_contact, 16);
  for (int r = 0; r < 16; ++r) {
    for (int c = 0; c < 16; ++c) {
      const std::size_t i = static_cast<std::size_t>(array.index(r, c));
      const double load = array.load()[i];
      EXPECT_NEAR(sum[i] / last, load, 0.02 * load + 1.5) << "taxel " << r << ", " << c;
      // The rim is frozen by its neighbours in contact (noise may freeze others briefly).
      if (load > 0) {
        EXPECT_EQ(cal.frozen()[i], 1) << "taxel " << r << ", " << c;
      }
    }
  }
  // Released: the output falls back to zero and drift tracking resumes.
  std::fill(array.load().begin(), array.load().end(), 0.0);
  cal.Calibrate(array.Read(), kDt, out);
  EXPECT_EQ(cal.last_report().in_contact, 0);
  EXPECT_NEAR(out[static_cast<std::size_t>(array.index(7, 7))], 0, 12);
}

TEST(TaxelCalibrator, DeadTaxelsFilledFromNeighbours) {
  FakeArray array(8, 8, 2.0);
  CalibrationData data = IdentityCalibration(8, 8);
  data.dead = {array.index(3, 3)};
  TaxelCalibrator cal(data, Options(50, 1.0));
  std::vector<float> out(64);
  for (int k = 0; k < 50; ++k) {
    std::vector<float> raw = array.Read();
    raw[static_cast<std::size_t>(array.index(6, 1))] = 321;  // stuck: never moves
    cal.Calibrate(raw, kDt, out);
  }
  ASSERT_TRUE(cal.tared());
  EXPECT_EQ(std::vector<int>(cal.dead_taxels().begin(), cal.dead_taxels().end()),
            (std::vector<int>{array.index(3, 3), array.index(6, 1)}));
  std::fill(array.load().begin(), array.load().end(), 200.0);
  std::vector<float> raw = array.Read();
  raw[static_cast<std::size_t>(array.index(3, 3))] = 4000;  // garbage from the dead taxel
  raw[static_cast<std::size_t>(array.index(6, 1))] = 321;
  ASSERT_EQ(cal.Calibrate(raw, kDt, out), CalibrationStatus::kCalibrated);
  EXPECT_NEAR(out[static_cast<std::size_t>(array.index(3, 3))], 200, 5);
  EXPECT_NEAR(out[static_cast<std::size_t>(array.index(6, 1))], 200, 5);
  EXPECT_EQ(cal.last_report().dead, 2);
  EXPECT_EQ(cal.last_report().filled, 2);
}

TEST(TaxelCalibrator, DeadTaxelInsideAContactFollowsItsDome) {
  // Dead taxels inside Hertz domes of radius 1.6 taxels at 30 positions and shapes: the
  // mean of the 8 neighbours is exact only on a plane; the quadratic through them follows
  // the dome. Errors as fractions of the contact's force.
  constexpr int kN = 14;
  double sq_mean = 0, sq_fill = 0;
  int n = 0;
  for (int k = 0; k < 30; ++k) {
    std::vector<float> load(kN * kN, 0.0f);
    const double x = 6.5 + 0.37 * k - std::floor(0.37 * k),
                 y = 6.5 + 0.61 * k - std::floor(0.61 * k);
    AddHertzBlob({x, y, 10000, 1.6, 1.6 * (0.7 + 0.01 * k), 0.1 * k}, kN, kN, 1.0, load, 16);
    double force = 0;
    for (const float v : load) force += v;
    for (int r = 1; r + 1 < kN; ++r) {
      for (int c = 1; c + 1 < kN; ++c) {
        const int dead = r * kN + c;
        if (load[dead] < 1) continue;
        CalibrationData data = IdentityCalibration(kN, kN);
        data.dead = {dead};
        TaxelCalibrator cal(data, Options(0, 0));  // offsets 0: the output is the load
        std::vector<float> raw(load), out(kN * kN);
        raw[dead] = 0;
        ASSERT_EQ(cal.Calibrate(raw, kDt, out), CalibrationStatus::kCalibrated);
        double mean = 0;
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc)
            mean += (dr || dc) ? load[dead + dr * kN + dc] / 8.0 : 0.0;
        }
        sq_mean += std::pow((mean - load[dead]) / force, 2);
        sq_fill += std::pow((out[dead] - load[dead]) / force, 2);
        ++n;
      }
    }
  }
  EXPECT_GT(std::sqrt(sq_mean / n), 0.04);
  EXPECT_LT(std::sqrt(sq_fill / n), 0.6 * std::sqrt(sq_mean / n));
  std::printf("[ measured ] dead-taxel fill RMS error: mean %.4f, quadratic %.4f of the force\n",
              std::sqrt(sq_mean / n), std::sqrt(sq_fill / n));
}

TEST(TaxelCalibrator, NoiselessSourceIsNotAllDead) {
  FakeArray array(4, 4, 0.0);
  TaxelCalibrator cal(IdentityCalibration(4, 4), Options(10, 1.0));
  std::vector<float> out(16);
  Tare(cal, array, out, 10);
  EXPECT_TRUE(cal.dead_taxels().empty());
}

TEST(TaxelCalibrator, SaturatedTaxelsDetectedAndBounded) {
  FakeArray array(8, 8, 2.0);
  TaxelCalibrator cal(IdentityCalibration(8, 8), Options(20, 1.0));
  std::vector<float> out(64);
  Tare(cal, array, out, 20);
  std::fill(array.load().begin(), array.load().end(), 500.0);
  std::vector<float> raw = array.Read();
  const auto i = static_cast<std::size_t>(array.index(4, 4));
  raw[i] = 4095;
  ASSERT_EQ(cal.Calibrate(raw, kDt, out), CalibrationStatus::kCalibrated);
  EXPECT_EQ(cal.last_report().saturated, 1);
  // The clipped reading is a lower bound: it stays when larger than the neighbours' mean.
  EXPECT_FLOAT_EQ(out[i], static_cast<float>(4095 - cal.baseline_counts()[i]));

  // Negative gain (counts fall under load): the low ADC limit saturates.
  CalibrationData inverted = IdentityCalibration(2, 2);
  inverted.gain_pa_per_count.assign(4, -1.0);
  inverted.offset_counts.assign(4, 4000);
  TaxelCalibrator down(inverted, Options(0, 0));
  std::vector<float> small(4);
  down.Calibrate(std::vector<float>{3000, 3000, 3000, 0}, kDt, small);
  EXPECT_EQ(down.last_report().saturated, 1);
  EXPECT_FLOAT_EQ(small[3], 4000);
}

TEST(TaxelCalibrator, NaNTaxelFilledAndBaselineKept) {
  FakeArray array(8, 8, 2.0);
  TaxelCalibrator cal(IdentityCalibration(8, 8), Options(20, 0.5));
  std::vector<float> out(64);
  Tare(cal, array, out, 20);
  std::vector<float> raw = array.Read();
  raw[10] = std::nanf("");
  ASSERT_EQ(cal.Calibrate(raw, kDt, out), CalibrationStatus::kCalibrated);
  EXPECT_EQ(cal.last_report().non_finite, 1);
  EXPECT_TRUE(std::isfinite(out[10]));
  EXPECT_LT(std::abs(out[10]), 12);
  EXPECT_TRUE(std::isfinite(cal.baseline_counts()[10]));
  raw = array.Read();
  raw[11] = -std::numeric_limits<float>::infinity();
  raw[12] = std::numeric_limits<float>::infinity();
  cal.Calibrate(raw, kDt, out);
  EXPECT_EQ(cal.last_report().non_finite, 2);
  EXPECT_TRUE(std::isfinite(out[11]) && std::isfinite(out[12]));
  EXPECT_TRUE(std::isfinite(cal.baseline_counts()[11]) && std::isfinite(cal.baseline_counts()[12]));
  cal.Calibrate(array.Read(), kDt, out);
  EXPECT_EQ(cal.last_report().non_finite, 0);
  for (float v : out) EXPECT_TRUE(std::isfinite(v));
}

TEST(TaxelCalibrator, WrongSizeIsRefusedNotACrash) {
  TaxelCalibrator cal(IdentityCalibration(4, 4), Options(0, 0));
  std::vector<float> raw(15, 100), out(16);
  EXPECT_EQ(cal.Calibrate(raw, kDt, out), CalibrationStatus::kWrongSize);
  std::vector<float> raw16(16, 100), out15(15);
  EXPECT_EQ(cal.Calibrate(raw16, kDt, out15), CalibrationStatus::kWrongSize);
}

TEST(TaxelCalibrator, RemovesCrosstalk) {
  for (const auto& [rows, cols] : {std::pair{16, 16}, std::pair{64, 64}}) {
    CalibrationData data = IdentityCalibration(rows, cols);
    data.crosstalk_ratio = 0.15;
    TaxelCalibratorOptions o = Options(0, 0);
    o.adc_max_counts = 1e9;
    TaxelCalibrator cal(data, o);
    ASSERT_TRUE(cal.has_crosstalk());
    const auto n = static_cast<std::size_t>(rows * cols);
    std::vector<float> truth(n), measured(n), out(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = static_cast<double>(i % static_cast<std::size_t>(cols)) - cols / 2.0;
      const double y = static_cast<double>(i / static_cast<std::size_t>(cols)) - rows / 2.0;
      truth[i] = static_cast<float>(100 + 3000 * std::exp(-(x * x + y * y) / 10));
    }
    data.Coupling().Multiply(truth, measured);
    ASSERT_EQ(cal.Calibrate(measured, kDt, out), CalibrationStatus::kCalibrated);
    for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(out[i], truth[i], 1e-4 * truth[i]);
  }
}

TEST(TaxelCalibrator, CalibrateDoesNotAllocate) {
#ifndef VTP_COUNTS_ALLOCATIONS
  GTEST_SKIP() << "allocation counting is off under sanitizers";
#else
  for (const bool ghost : {false, true}) {  // symmetric C, and a one-sided one (LU)
    FakeArray array(32, 32, 2.0);
    CalibrationData data = IdentityCalibration(32, 32);
    if (ghost) {
      data.crosstalk_symmetric = false;
      for (int i = 0; i < 1024; ++i) {
        if (i % 32 > 0) data.crosstalk_triplets.push_back({i, i - 1, 0.05});
      }
    } else {
      data.crosstalk_ratio = 0.1;
    }
    data.pwl = {PiecewiseLinear({-100, 0, 1000}, {-100, 0, 3000})};
    data.dead = {5, 77};
    TaxelCalibrator cal(data, Options(10, 1.0));
    std::vector<float> out(1024);
    for (int k = 0; k < 10; ++k) cal.Calibrate(array.Read(), kDt, out);
    std::vector<float> raw = array.Read();
    raw[3] = 4095;
    raw[9] = std::nanf("");
    cal.Calibrate(raw, kDt, out);  // warm
    const long before = g_allocations.load();
    for (int k = 0; k < 100; ++k) {
      raw[500] = k % 2 ? 4095 : std::nanf("");
      raw[501] = 400;
      cal.Calibrate(raw, kDt * (1 + k % 3), out);
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << (ghost ? "non-symmetric" : "symmetric");
  }
#endif
}

// --- The stage, through the harness -------------------------------------------------

TactileFrame RawFrame(const std::vector<float>& values, int rows, int cols) {
  TactileFrame f;
  f.sensor_id = 4;
  f.rows = rows;
  f.cols = cols;
  f.pitch_m = 0.005;
  f.layout = TactileLayout::kCylinder;
  f.radius_m = 0.01;
  std::copy(values.begin(), values.end(), f.values.begin());
  return f;
}

TEST(TaxelCalibrationStage, TaresThenEmitsPressureFrames) {
  TaxelCalibrationParams p;
  p.tare_frames = 10;
  p.gain_pa_per_count = 10;
  TaxelCalibration stage(p);
  testing::StageHarness h(stage);
  h.Watch<TactileFrame>("frames");
  FakeArray array(16, 16, 2.0);
  for (int k = 0; k < 10; ++k) h.Feed("raw", RawFrame(array.Read(), 16, 16), k * 1'000'000);
  std::fill(array.load().begin(), array.load().end(), 50.0);
  for (int k = 10; k < 15; ++k) h.Feed("raw", RawFrame(array.Read(), 16, 16), k * 1'000'000);
  h.ProcessAll();
  const auto out = h.Drain<TactileFrame>("frames");
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(stage.frames_calibrated(), 5u);
  const TactileFrame& f = out.back().payload;
  EXPECT_EQ(f.unit, TactileUnit::kPressurePa);
  EXPECT_EQ(f.sensor_id, 4u);
  EXPECT_EQ(f.rows, 16);
  EXPECT_EQ(f.cols, 16);
  EXPECT_EQ(f.pitch_m, 0.005);
  EXPECT_EQ(f.layout, TactileLayout::kCylinder);
  EXPECT_EQ(f.radius_m, 0.01);
  EXPECT_EQ(out.back().origin_ns, 14'000'000);
  EXPECT_NEAR(f.at(8, 8), 500, 120);
  EXPECT_EQ(stage.metrics().bad_inputs.Get(), 0u);
}

TEST(TaxelCalibrationStage, MalformedFramesCountedNotFatal) {
  TaxelCalibrationParams p;
  p.tare_frames = 2;
  TaxelCalibration stage(p);
  testing::StageHarness h(stage);
  h.Watch<TactileFrame>("frames");
  const std::vector<float> flat(64, 100);
  h.Feed("raw", RawFrame(flat, 8, 8));
  h.Feed("raw", RawFrame(flat, 8, 8));
  h.Feed("raw", RawFrame(flat, 4, 16));  // other dimensions than calibrated
  TactileFrame pressure = RawFrame(flat, 8, 8);
  pressure.unit = TactileUnit::kPressurePa;  // already calibrated
  h.Feed("raw", pressure);
  TactileFrame other = RawFrame(flat, 8, 8);
  other.sensor_id = 9;  // another sensor
  h.Feed("raw", other);
  TactileFrame too_big = RawFrame(flat, 8, 8);
  too_big.rows = 64;
  too_big.cols = 64;
  h.Feed("raw", too_big);
  std::vector<float> with_nan = flat;
  with_nan[20] = std::nanf("");
  h.Feed("raw", RawFrame(with_nan, 8, 8));  // filled and emitted, but counted
  h.Feed("raw", RawFrame(flat, 8, 8));
  h.ProcessAll();
  EXPECT_EQ(h.Drain<TactileFrame>("frames").size(), 2u);
  EXPECT_EQ(stage.metrics().bad_inputs.Get(), 5u);
  EXPECT_EQ(stage.non_finite_taxels(), 1u);
}

TEST(TaxelCalibrationStage, UsesTheCalibrationFile) {
  const std::string path = vtp::testing::TempPath("stage_calibration.yaml");
  CalibrationData data = IdentityCalibration(2, 2, 4);
  data.gain_pa_per_count = {1, 2, 3, 4};
  data.offset_counts.assign(4, 100);
  data.dead = {3};
  WriteCalibrationFile(path, data);
  TaxelCalibrationParams p;
  p.calibration = path;
  p.tare_frames = 0;
  TaxelCalibration stage(p);
  testing::StageHarness h(stage);
  h.Watch<TactileFrame>("frames");
  h.Feed("raw", RawFrame({110, 110, 110, 0}, 2, 2));
  h.ProcessAll();
  const auto out = h.Drain<TactileFrame>("frames");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out[0].payload.values[0], 10);
  EXPECT_FLOAT_EQ(out[0].payload.values[1], 20);
  EXPECT_FLOAT_EQ(out[0].payload.values[2], 30);
  EXPECT_FLOAT_EQ(out[0].payload.values[3], 20);  // dead: mean of its three neighbours
  EXPECT_EQ(stage.dead_taxels(), 1u);
}

TEST(TaxelCalibrationStage, RemovesANonSymmetricCrosstalkFromTheFile) {
  // A scan ghost: taxel c reads 10 % of taxel c − 1 (and c − 1 nothing of c).
  const std::string path = vtp::testing::TempPath("stage_ghost_calibration.yaml");
  CalibrationData data = IdentityCalibration(1, 3, 4);
  data.offset_counts.assign(3, 100);
  data.crosstalk_symmetric = false;
  data.crosstalk_triplets = {{1, 0, 0.1}, {2, 1, 0.1}};
  WriteCalibrationFile(path, data);
  TaxelCalibrationParams p;
  p.calibration = path;
  p.tare_frames = 0;
  TaxelCalibration stage(p);
  testing::StageHarness h(stage);
  h.Watch<TactileFrame>("frames");
  h.Feed("raw", RawFrame({110, 121, 132}, 1, 3));  // 100 + C·(10, 20, 30)
  h.ProcessAll();
  const auto out = h.Drain<TactileFrame>("frames");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].payload.values[0], 10, 1e-4);
  EXPECT_NEAR(out[0].payload.values[1], 20, 1e-4);
  EXPECT_NEAR(out[0].payload.values[2], 30, 1e-4);
}

TEST(TaxelCalibrationStage, InvertsAnExponentialSaturationWithoutAFile) {
  // Counts = 100 + R(q), R(q) = p_sat (1 − exp(−q / p_sat)) at 1 Pa per count: a linear
  // gain reads 10 kPa as 9063 Pa (−9.4 %) and 40 kPa as 27 534 Pa (−31 %).
  constexpr double kSat = 50e3;
  const double qs[] = {0, 10e3, 40e3};
  std::vector<float> counts;
  for (double q : qs) counts.push_back(static_cast<float>(100 + SaturationResponse(q, kSat)));
  TaxelCalibrationParams p;
  p.rows = 1;
  p.cols = 3;
  p.tare_frames = 1;  // the unloaded frame
  p.drift_tau_s = 0;
  p.adc_max_counts = 1e6;
  p.saturation_pressure_pa = kSat;
  ASSERT_NO_THROW(ValidateParams(p));
  TaxelCalibration stage(p);
  testing::StageHarness h(stage);
  h.Watch<TactileFrame>("frames");
  h.Feed("raw", RawFrame({100, 100, 100}, 1, 3), 1'000'000);
  h.Feed("raw", RawFrame(counts, 1, 3), 2'000'000);
  h.ProcessAll();
  const auto out = h.Drain<TactileFrame>("frames");
  ASSERT_EQ(out.size(), 1u);
  for (int i = 0; i < 3; ++i) {
    // The 161-point curve interpolates within about (2.05 p_sat / 160)² / (8 p_sat) = 1 Pa.
    EXPECT_NEAR(out[0].payload.values[static_cast<std::size_t>(i)], qs[i], 2.0) << "taxel " << i;
  }
  p.pwl_file = "curve.yaml";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "saturation_pressure_pa", "0 with a calibration file");
}

TEST(TaxelCalibrationStage, ConflictingConfigurationIsAConfigError) {
  const std::string path = vtp::testing::TempPath("stage_conflict.yaml");
  CalibrationData data = IdentityCalibration(2, 2);
  data.crosstalk_ratio = 0.1;
  WriteCalibrationFile(path, data);
  TaxelCalibrationParams p;
  p.calibration = path;
  p.rows = 4;
  p.cols = 4;
  TaxelCalibration wrong_size(p);
  try {
    wrong_size.Start();
    FAIL() << "dimensions that differ from the file accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "rows");
  }
  p.rows = p.cols = 0;
  p.crosstalk_ratio = 0.05;
  TaxelCalibration twice(p);
  EXPECT_CONFIG_ERROR(twice.Start(), "crosstalk_ratio", "has its own crosstalk");
  p.crosstalk_ratio = 0;
  p.calibration = "/nonexistent/calibration.yaml";
  TaxelCalibration missing(p);
  EXPECT_THROW(missing.Start(), ConfigError);
}

TEST(TaxelCalibrationParams, ValidateNamesTheField) {
  EXPECT_NO_THROW(ValidateParams(TaxelCalibrationParams{}));
  TaxelCalibrationParams p;
  p.crosstalk_ratio = 0.3;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "crosstalk_ratio",
                      "crosstalk_ratio = 0.3: must be in [0, 0.25) (the coupling matrix must stay "
                      "positive definite)");
  p = {};
  p.rows = 8;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "cols", "cols = 0: must be 0 exactly when rows is 0");
  p = {};
  p.cols = 8;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "cols", "cols = 8: must be 0 exactly when rows is 0");
  p = {};
  p.rows = -2;
  p.cols = -2;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "rows", "rows = -2: must be >= 0");
  p = {};
  p.rows = 64;
  p.cols = 32;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "rows", "rows = 64: must be such that rows·cols <= 1024");
  p = {};
  p.calibration = "x.yaml";
  p.gain_pa_per_count = 3;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "gain_pa_per_count",
                      "gain_pa_per_count = 3: must be 1 with a calibration file");
  p = {};
  p.gain_pa_per_count = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "gain_pa_per_count",
                      "gain_pa_per_count = 0: must be finite and non-zero");
  p = {};
  p.tare_frames = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "tare_frames", "must be in [0, 1000000]");
  p = {};
  p.drift_tau_s = std::nan("");
  EXPECT_CONFIG_ERROR(ValidateParams(p), "drift_tau_s", "must be finite and >= 0 s");
  p = {};
  p.contact_threshold_sigma = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "contact_threshold_sigma", "must be finite and > 0");
  p = {};
  p.noise_floor_counts = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "noise_floor_counts", "must be finite and > 0");
  p = {};
  p.adc_min_counts = std::numeric_limits<double>::infinity();
  EXPECT_CONFIG_ERROR(ValidateParams(p), "adc_min_counts", "adc_min_counts = inf: must be finite");
  p = {};
  p.adc_max_counts = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "adc_max_counts",
                      "adc_max_counts = -1: must be finite and > adc_min_counts (0)");
}

TEST(TaxelCalibrationStage, InTheCatalog) {
  const KindInfo* kind = BuiltinCatalog().Find("TaxelCalibration");
  ASSERT_NE(kind, nullptr);
  EXPECT_FALSE(kind->is_source);
  ASSERT_EQ(kind->ports.size(), 2u);
  std::vector<ParamProblem> problems;
  EXPECT_NE(kind->make(YAML::Node(), problems), nullptr);
  EXPECT_TRUE(problems.empty());
}

}  // namespace
}  // namespace vtp
