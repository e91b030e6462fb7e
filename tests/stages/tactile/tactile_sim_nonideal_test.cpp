// Each of TactileSim's non-idealities, one at a time, against TrueCalibration().
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pipeline/config_error.h"
#include "stages/sim/tactile_sim_model.h"
#include "tests/testing/expect_config_error.h"

namespace vtp {
namespace {

/// Every non-ideality off, but not through `ideal`, so a test can turn one back on.
TactileSimParams Clean() {
  TactileSimParams p;
  p.motion = "slide";  // pressed from ramp_s on, still (speed 0)
  p.speed_m_s = 0;
  p.SwitchOffNonidealities();
  return p;
}

struct Output {
  TactileFrame frame;
  ContactTruth truth;
  std::vector<double> force_n;
};

Output Render(TactileSimModel& model, double t_s) {
  Output o;
  model.Render(t_s, o.frame, o.truth);
  o.force_n.assign(model.TaxelForces().begin(), model.TaxelForces().end());
  return o;
}

double Stddev(const std::vector<double>& v) {
  double mean = 0, sq = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  for (double x : v) sq += (x - mean) * (x - mean);
  return std::sqrt(sq / static_cast<double>(v.size() - 1));
}

TEST(TactileSimNonideal, GainSpreadScalesEachTaxelByItsTrueGain) {
  TactileSimParams p = Clean();
  p.gain_spread = 0.1;
  p.contact_radius_m = 0.03;  // many loaded taxels
  TactileSimModel model(p);
  const TactileSimCalibration& cal = model.TrueCalibration();
  const Output o = Render(model, 1.0);
  int checked = 0;
  std::vector<double> gains;
  for (int i = 0; i < o.frame.size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    gains.push_back(cal.gain[k]);
    if (o.force_n[k] < 0.01) continue;
    const double expected = p.baseline_counts + cal.gain[k] * p.counts_per_n * o.force_n[k];
    EXPECT_NEAR(o.frame.values[k], expected, 0.5 + 1e-9) << i;
    // ... and not what a nominal gain would give, where the gain is far from 1.
    if (std::abs(cal.gain[k] - 1) > 0.05) {
      EXPECT_GT(std::abs(o.frame.values[k] - (p.baseline_counts + p.counts_per_n * o.force_n[k])),
                1);
    }
    ++checked;
  }
  EXPECT_GT(checked, 50);
  EXPECT_NEAR(Stddev(gains), 0.1, 0.015);
}

TEST(TactileSimNonideal, SpreadsComeFromFixedDrawsScaledByTheirParameter) {
  TactileSimParams p = Clean();
  p.gain_spread = 0.1;
  p.offset_spread_counts = 5;
  TactileSimModel a(p);
  p.gain_spread = 0.2;
  p.offset_spread_counts = 10;
  p.noise_counts = 3;  // changes no calibration draw
  TactileSimModel b(p);
  for (int i = 0; i < a.TrueCalibration().size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    EXPECT_NEAR(b.TrueCalibration().gain[k] - 1, 2 * (a.TrueCalibration().gain[k] - 1), 1e-12);
    EXPECT_NEAR(b.TrueCalibration().offset_counts[k] - p.baseline_counts,
                2 * (a.TrueCalibration().offset_counts[k] - p.baseline_counts), 1e-9);
  }
}

TEST(TactileSimNonideal, UnloadedTaxelsReadTheirTrueOffsets) {
  TactileSimParams p = Clean();
  p.motion = "none";
  p.offset_spread_counts = 20;
  TactileSimModel model(p);
  const Output o = Render(model, 0.5);
  std::vector<double> offsets;
  for (int i = 0; i < o.frame.size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    EXPECT_EQ(o.frame.values[k], std::round(model.TrueCalibration().offset_counts[k]));
    offsets.push_back(model.TrueCalibration().offset_counts[k]);
  }
  EXPECT_NEAR(Stddev(offsets), 20, 3);
}

TEST(TactileSimNonideal, NonlinearResponseSaturatesAsTheCalibrationSays) {
  TactileSimParams p = Clean();
  p.saturation_pressure_pa = 10e3;
  p.counts_per_n = 1000;
  TactileSimModel model(p);
  const TactileSimCalibration& cal = model.TrueCalibration();
  const Output o = Render(model, 1.0);
  const double area = p.pitch_m * p.pitch_m;
  bool compressed = false;
  for (int i = 0; i < o.frame.size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double pressure = o.force_n[k] / area;
    const double expected =
        p.baseline_counts + p.counts_per_n * area * 10e3 * (1 - std::exp(-pressure / 10e3));
    EXPECT_NEAR(o.frame.values[k], expected, 0.5 + 1e-9);
    EXPECT_NEAR(cal.Counts(i, pressure, 1.0), expected, 1e-9);
    const double linear = p.baseline_counts + p.counts_per_n * o.force_n[k];
    if (linear - o.frame.values[k] > 0.25 * (linear - p.baseline_counts) && pressure > 5e3) {
      compressed = true;
    }
  }
  EXPECT_TRUE(compressed) << "the peak pressure should read well below linear";
}

TEST(TactileSimNonideal, AdcClipsAt4095) {
  TactileSimParams p = Clean();
  p.peak_force_n = 50;
  TactileSimModel model(p);
  const Output o = Render(model, 1.0);
  int clipped = 0;
  for (int i = 0; i < o.frame.size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    EXPECT_LE(o.frame.values[k], 4095);
    if (model.TrueCalibration().Counts(i, o.force_n[k] / (p.pitch_m * p.pitch_m), 1.0) > 4095) {
      EXPECT_EQ(o.frame.values[k], 4095);
      ++clipped;
    }
  }
  EXPECT_GT(clipped, 4);
}

TEST(TactileSimNonideal, InvertedFlipsEveryReadingIncludingNoise) {
  TactileSimParams p;  // the realistic defaults, faults aside
  p.dead_taxels = 0;
  TactileSimModel normal(p);
  p.inverted = true;
  TactileSimModel inverted(p);
  for (double t : {0.1, 0.6, 0.8}) {
    const Output a = Render(normal, t), b = Render(inverted, t);
    float lowest = 4095;
    for (int i = 0; i < a.frame.size(); ++i) {
      const auto k = static_cast<std::size_t>(i);
      EXPECT_EQ(b.frame.values[k], 4095 - a.frame.values[k]);
      lowest = std::min(lowest, b.frame.values[k]);
    }
    if (a.truth.count > 0) {
      EXPECT_LT(lowest, 3500) << "counts fall with pressure";
    }
  }
}

TEST(TactileSimNonideal, CrosstalkGivesEachNeighbourTheRatioOfTheSignal) {
  TactileSimParams p = Clean();
  p.coupling_ratio = 0.05;
  p.indenter = "punch";
  p.punch_radius_m = 0.001;  // inside one taxel
  p.peak_force_n = 0.5;
  p.start_x_m = 0.5 * p.pitch_m;  // the centre of taxel (7, 8): x = 8 pitch, y = 7 pitch
  p.start_y_m = -0.5 * p.pitch_m;
  TactileSimModel model(p);
  const Output o = Render(model, 1.0);
  const auto at = [&](int r, int c) {
    return o.frame.values[static_cast<std::size_t>(r * p.cols + c)] - p.baseline_counts;
  };
  const double signal = at(7, 8);
  EXPECT_NEAR(signal, p.counts_per_n * p.peak_force_n, 0.5);
  for (const auto& [r, c] : {std::pair{6, 8}, {8, 8}, {7, 7}, {7, 9}}) {
    EXPECT_NEAR(at(r, c) / signal, p.coupling_ratio, 0.5 / signal) << r << "," << c;
  }
  for (const auto& [r, c] : {std::pair{6, 7}, {8, 9}, {5, 8}, {7, 10}}) EXPECT_EQ(at(r, c), 0);
}

TEST(TactileSimNonideal, ScanGhostGivesTheNextTaxelInTheRowItsRatio) {
  TactileSimParams p = Clean();
  p.scan_ghost_ratio = 0.04;  // no symmetric coupling: the ghost alone
  p.indenter = "punch";
  p.punch_radius_m = 0.001;  // inside one taxel
  p.peak_force_n = 0.5;
  p.start_x_m = 0.5 * p.pitch_m;  // the centre of taxel (7, 8)
  p.start_y_m = -0.5 * p.pitch_m;
  TactileSimModel model(p);
  EXPECT_EQ(model.TrueCalibration().scan_ghost_ratio, 0.04);
  const Output o = Render(model, 1.0);
  const auto at = [&](int r, int c) {
    return o.frame.values[static_cast<std::size_t>(r * p.cols + c)] - p.baseline_counts;
  };
  const double signal = at(7, 8);
  EXPECT_NEAR(signal, p.counts_per_n * p.peak_force_n, 0.5);
  // Read just after (7, 8): the one-sided ghost; nothing before it or in other rows.
  EXPECT_NEAR(at(7, 9) / signal, p.scan_ghost_ratio, 0.5 / signal);
  for (const auto& [r, c] : {std::pair{7, 7}, {6, 8}, {8, 8}, {7, 10}}) EXPECT_EQ(at(r, c), 0);
  p.coupling_ratio = 0.2;  // 4 × 0.2 + 0.25: a taxel would take more than itself
  p.scan_ghost_ratio = 0.24;
  EXPECT_CONFIG_ERROR(TactileSimModel model(p), "scan_ghost_ratio",
                      "4 × coupling_ratio + scan_ghost_ratio < 1");
}

TEST(TactileSimNonideal, CrosstalkCouplesAcrossTheSeamOfAFullCylinder) {
  TactileSimParams p = Clean();
  p.layout = "cylinder";  // radius 0: the 16 columns go once round
  p.coupling_ratio = 0.1;
  p.indenter = "punch";
  p.punch_radius_m = 0.001;
  p.peak_force_n = 0.5;
  p.start_x_m = -7.5 * p.pitch_m;  // the centre of taxel (8, 0)
  p.start_y_m = 0.5 * p.pitch_m;
  TactileSimModel model(p);
  EXPECT_TRUE(model.TrueCalibration().wraps_columns);
  const Output o = Render(model, 1.0);
  const auto at = [&](int r, int c) {
    return o.frame.values[static_cast<std::size_t>(r * p.cols + c)] - p.baseline_counts;
  };
  const double signal = at(8, 0);
  EXPECT_NEAR(signal, p.counts_per_n * p.peak_force_n, 0.5);
  EXPECT_NEAR(at(8, 15) / signal, p.coupling_ratio, 0.5 / signal);  // across the seam
  EXPECT_NEAR(at(8, 1) / signal, p.coupling_ratio, 0.5 / signal);
  EXPECT_EQ(at(8, 14), 0);
}

TEST(TactileSimNonideal, NoiseHasTheSetStandardDeviation) {
  TactileSimParams p = Clean();
  p.motion = "none";
  p.noise_counts = 3;
  p.offset_spread_counts = 10;
  TactileSimModel model(p);
  std::vector<double> residual;
  for (int f = 0; f < 50; ++f) {
    const Output o = Render(model, f * 0.001);
    for (int i = 0; i < o.frame.size(); ++i) {
      const auto k = static_cast<std::size_t>(i);
      residual.push_back(o.frame.values[k] - model.TrueCalibration().offset_counts[k]);
    }
  }
  double mean = 0;
  for (double r : residual) mean += r;
  mean /= static_cast<double>(residual.size());
  EXPECT_NEAR(mean, 0, 0.1);
  // Rounding adds 1/12 count² of variance.
  EXPECT_NEAR(Stddev(residual), std::sqrt(9 + 1.0 / 12), 0.1);
}

TEST(TactileSimNonideal, DeadTaxelsReadZeroOrTheirOffsetUnderLoad) {
  for (bool reads_offset : {false, true}) {
    TactileSimParams p = Clean();
    p.dead_taxels = 5;
    p.dead_reads_offset = reads_offset;
    p.offset_spread_counts = 10;
    p.contact_radius_m = 0.06;  // loads nearly the whole array
    p.peak_force_n = 30;
    TactileSimModel model(p);
    const TactileSimCalibration& cal = model.TrueCalibration();
    ASSERT_EQ(cal.dead_count, 5);
    const Output o = Render(model, 1.0);
    for (int d = 0; d < cal.dead_count; ++d) {
      const auto k = static_cast<std::size_t>(cal.dead_taxels[static_cast<std::size_t>(d)]);
      EXPECT_EQ(cal.fault[k], TaxelFault::kDead);
      const float expected = reads_offset ? std::round(cal.offset_counts[k]) : 0.0f;
      EXPECT_EQ(o.frame.values[k], expected);
      EXPECT_EQ(cal.fault_counts[k], expected);
    }
    int alive_loaded = 0;
    for (int i = 0; i < o.frame.size(); ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (cal.fault[k] == TaxelFault::kNone && o.frame.values[k] > cal.offset_counts[k] + 50) {
        ++alive_loaded;
      }
    }
    EXPECT_GT(alive_loaded, 150);
  }
}

TEST(TactileSimNonideal, StuckTaxelsReadTheirStuckValue) {
  TactileSimParams p = Clean();
  p.dead_taxels = 2;
  p.stuck_taxels = 3;
  p.stuck_counts = 3000;
  p.noise_counts = 2;
  TactileSimModel model(p);
  const TactileSimCalibration& cal = model.TrueCalibration();
  ASSERT_EQ(cal.stuck_count, 3);
  ASSERT_EQ(cal.dead_count, 2);
  for (double t : {0.0, 0.7, 1.4}) {
    const Output o = Render(model, t);
    for (int s = 0; s < cal.stuck_count; ++s) {
      const auto k = static_cast<std::size_t>(cal.stuck_taxels[static_cast<std::size_t>(s)]);
      EXPECT_EQ(o.frame.values[k], 3000);
      EXPECT_EQ(cal.fault[k], TaxelFault::kStuck);
      for (int d = 0; d < cal.dead_count; ++d) {  // distinct taxels
        EXPECT_NE(cal.stuck_taxels[static_cast<std::size_t>(s)],
                  cal.dead_taxels[static_cast<std::size_t>(d)]);
      }
    }
  }
}

TEST(TactileSimNonideal, BaselineDriftGrowsLinearlyWithARandomSignPerTaxel) {
  TactileSimParams p = Clean();
  p.motion = "none";
  p.drift_counts_per_s = 2;
  p.baseline_counts = 500;  // so that a minute of drift stays inside the ADC's range
  p.offset_spread_counts = 10;
  TactileSimModel model(p);
  const TactileSimCalibration& cal = model.TrueCalibration();
  int rising = 0;
  for (int i = 0; i < cal.size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    EXPECT_EQ(std::abs(cal.drift_counts_per_s[k]), 2);
    rising += cal.drift_counts_per_s[k] > 0;
  }
  EXPECT_GT(rising, 96);  // of 256, about half
  EXPECT_LT(rising, 160);
  for (double t : {0.0, 10.0, 25.0, 60.0}) {
    const Output o = Render(model, t);
    for (int i = 0; i < o.frame.size(); ++i) {
      const auto k = static_cast<std::size_t>(i);
      EXPECT_NEAR(o.frame.values[k], cal.offset_counts[k] + cal.drift_counts_per_s[k] * t,
                  0.5 + 1e-9);
    }
  }
}

TEST(TactileSimNonideal, IdealTurnsEveryNonidealityOff) {
  TactileSimParams p;  // realistic defaults ...
  p.ideal = true;      // ... all off
  TactileSimModel model(p);
  const TactileSimCalibration& cal = model.TrueCalibration();
  EXPECT_EQ(cal.dead_count + cal.stuck_count, 0);
  EXPECT_EQ(cal.coupling_ratio, 0);
  EXPECT_EQ(cal.saturation_pressure_pa, 0);
  const Output o = Render(model, 0.75);
  for (int i = 0; i < o.frame.size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    EXPECT_EQ(cal.gain[k], 1);
    EXPECT_EQ(cal.offset_counts[k], p.baseline_counts);
    EXPECT_EQ(o.frame.values[k], std::round(p.baseline_counts + p.counts_per_n * o.force_n[k]));
  }
}

TEST(TactileSimNonideal, RealisticDefaultsShowEveryEffect) {
  const TactileSimParams p;
  TactileSimModel model(p);
  const TactileSimCalibration& cal = model.TrueCalibration();
  EXPECT_GT(cal.saturation_pressure_pa, 0);
  EXPECT_GT(cal.coupling_ratio, 0);
  EXPECT_GT(cal.noise_counts, 0);
  EXPECT_EQ(cal.dead_count, p.dead_taxels);
  EXPECT_GT(p.gain_spread, 0);
  EXPECT_GT(p.drift_counts_per_s, 0);
  EXPECT_FALSE(cal.inverted);
}

}  // namespace
}  // namespace vtp
