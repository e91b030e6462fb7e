#include "stages/sim/tactile_sim.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "pipeline/param_visitors.h"
#include "pipeline/params.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

struct Moments {
  double sum = 0, x = 0, y = 0;
};

/// Force-weighted taxel-centre moments of a noiseless frame (counts above `baseline`).
Moments PressureMoments(const TactileFrame& f, double baseline, double counts_per_n) {
  Moments m;
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      const double w = (f.at(r, c) - baseline) / counts_per_n;
      m.sum += w;
      m.x += w * c * f.pitch_m;
      m.y += w * r * f.pitch_m;
    }
  }
  return m;
}

TEST(TactileSimModel, NoiselessFrameMatchesTruthWhileHolding) {
  TactileSimParams p;
  p.ideal = true;
  p.path_radius_m = 0.01;
  TactileSimModel model(p);
  TactileFrame frame;
  ContactTruth truth;
  // 0.5-1.0 s of a 2 s press cycle is the hold at peak force, the sphere circling.
  for (double t = 0.55; t < 1.0; t += 0.05) {
    model.Render(t, frame, truth);
    ASSERT_EQ(truth.count, 1);
    EXPECT_DOUBLE_EQ(truth.contacts[0].force_n, p.peak_force_n);
    const Moments m = PressureMoments(frame, p.baseline_counts, p.counts_per_n);
    ASSERT_GT(m.sum, 0);
    // Integrated over each taxel's square, the taxel-centre centroid of a contact 3.2
    // taxels across is within 0.01 pitch of the true one.
    EXPECT_NEAR(m.x / m.sum, truth.contacts[0].x_m, 0.01 * p.pitch_m) << t;
    EXPECT_NEAR(m.y / m.sum, truth.contacts[0].y_m, 0.01 * p.pitch_m) << t;
    EXPECT_NEAR(m.sum, p.peak_force_n, 0.005 * p.peak_force_n);
  }
}

TEST(TactileSimModel, RestPhaseHasNoContactAndBaselineCounts) {
  TactileSimParams p;
  p.ideal = true;
  TactileSimModel model(p);
  TactileFrame frame;
  ContactTruth truth;
  model.Render(1.8, frame, truth);  // last quarter of the cycle: rest
  EXPECT_EQ(truth.count, 0);
  for (int i = 0; i < frame.size(); ++i) EXPECT_EQ(frame.values[static_cast<std::size_t>(i)], 100);
}

TEST(TactileSimModel, SameSeedSameFramesOtherSeedOtherFrames) {
  TactileSimParams p;  // every non-ideality on
  p.dead_taxels = 2;
  p.stuck_taxels = 2;
  TactileSimModel a(p), b(p);
  p.seed = 2;
  TactileSimModel c(p);
  TactileFrame fa, fb, fc;
  ContactTruth ta, tb, tc;
  bool differs = false;
  for (int i = 0; i < 20; ++i) {
    a.Render(i * 0.05, fa, ta);
    b.Render(i * 0.05, fb, tb);
    c.Render(i * 0.05, fc, tc);
    EXPECT_EQ(fa.values, fb.values);
    EXPECT_EQ(ta.count, tb.count);
    EXPECT_EQ(ta.contacts[0].x_m, tb.contacts[0].x_m);
    EXPECT_EQ(ta.contacts[0].x_m, tc.contacts[0].x_m);  // the truth does not depend on it
    differs = differs || fa.values != fc.values;
  }
  EXPECT_TRUE(differs);
  EXPECT_EQ(a.TrueCalibration().gain, b.TrueCalibration().gain);
  EXPECT_EQ(a.TrueCalibration().dead_taxels, b.TrueCalibration().dead_taxels);
  EXPECT_NE(a.TrueCalibration().gain, c.TrueCalibration().gain);
  EXPECT_NE(a.TrueCalibration().offset_counts, c.TrueCalibration().offset_counts);
}

TEST(TactileSimModel, CountsSaturateAt12Bits) {
  TactileSimParams p;
  p.peak_force_n = 100;
  p.path_radius_m = 0;
  TactileSimModel model(p);
  TactileFrame frame;
  ContactTruth truth;
  model.Render(0.75, frame, truth);
  float peak = 0;
  for (int i = 0; i < frame.size(); ++i)
    peak = std::max(peak, frame.values[static_cast<std::size_t>(i)]);
  EXPECT_EQ(peak, 4095);
}

TEST(TactileSimModel, CylinderWrapsColumnsAcrossTheSeam) {
  TactileSimParams p;
  p.ideal = true;
  p.layout = "cylinder";  // radius 0: 16 columns once round, C = 80 mm
  p.motion = "slide";
  p.speed_m_s = 0.04;  // once round in 2 s, from onset 0.5 s
  p.distance_m = 0.08;
  p.start_x_m = -7.5 * p.pitch_m + 0.0015;  // 1.5 mm right of column 0's centre
  TactileSimModel model(p);
  const double turn = 16 * p.pitch_m;
  EXPECT_NEAR(model.radius_m(), turn / (2 * M_PI), 1e-15);
  TactileFrame frame;
  ContactTruth truth;
  for (double t : {0.3, 0.5 + 0.0015 / 0.04 + 0.25 / 0.04 * p.pitch_m, 1.2, 2.5, 3.0}) {
    model.Render(t, frame, truth);
    EXPECT_EQ(frame.layout, TactileLayout::kCylinder);
    EXPECT_DOUBLE_EQ(frame.radius_m, model.radius_m());
    ASSERT_EQ(truth.count, 1);
    // Nothing is lost off an edge: the sensor goes all the way round.
    EXPECT_NEAR(truth.contacts[0].force_n, p.peak_force_n, 1e-9 * p.peak_force_n);
    EXPECT_GE(truth.contacts[0].x_m, -0.5 * p.pitch_m);
    EXPECT_LT(truth.contacts[0].x_m, turn - 0.5 * p.pitch_m);
    // Circular centroid of the columns, unwrapped about the truth.
    double sum = 0, sx = 0;
    for (int r = 0; r < frame.rows; ++r) {
      for (int c = 0; c < frame.cols; ++c) {
        const double w = (frame.at(r, c) - p.baseline_counts) / p.counts_per_n;
        const double x = c * p.pitch_m;
        sum += w;
        sx += w * (truth.contacts[0].x_m + std::remainder(x - truth.contacts[0].x_m, turn));
      }
    }
    EXPECT_NEAR(sum, p.peak_force_n, 0.005 * p.peak_force_n) << t;
    EXPECT_NEAR(sx / sum, truth.contacts[0].x_m, 0.01 * p.pitch_m) << t;
  }
  // The contact sits across the seam at t = 0.3: both end columns carry load.
  model.Render(0.3, frame, truth);
  EXPECT_GT(frame.at(7, 15) - p.baseline_counts, 100);
  EXPECT_GT(frame.at(7, 0) - p.baseline_counts, 100);
  // After a whole turn it is back where it started.
  ContactTruth later;
  model.Render(3.0, frame, later);
  EXPECT_NEAR(later.contacts[0].x_m, truth.contacts[0].x_m, 1e-12);
}

TEST(TactileSimModel, PartialCylinderLosesWhatPassesTheEnd) {
  TactileSimParams p;
  p.ideal = true;
  p.layout = "cylinder";
  p.radius_m = 0.02;  // circumference 126 mm; the array covers 80 mm of it
  p.motion = "slide";
  p.speed_m_s = 0.02;
  p.distance_m = 0.06;
  TactileSimModel model(p);
  TactileFrame frame;
  ContactTruth truth;
  bool clipped = false, gone = false;
  for (double t = 0.3; t < 3.5; t += 0.1) {
    model.Render(t, frame, truth);
    double sum = 0;
    for (double f : model.TaxelForces()) sum += f;
    if (truth.count == 0) {
      gone = true;
      EXPECT_NEAR(sum, 0, 1e-12);
      continue;
    }
    if (truth.contacts[0].force_n < 0.99 * p.peak_force_n) clipped = true;
    EXPECT_NEAR(sum, truth.contacts[0].force_n, 0.005 * p.peak_force_n) << t;
  }
  EXPECT_TRUE(clipped);
  EXPECT_TRUE(gone);  // in the 46 mm gap with no taxels
}

TEST(TactileSimParams, ValidateNamesFieldValueAndRule) {
  TactileSimParams p;
  EXPECT_NO_THROW(ValidateParams(p));
  p.rows = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "rows", "rows = 0: must be in [1, 32]");
  p = {};
  p.layout = "sphere";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "layout",
                      "layout = \"sphere\": must be one of: flat, cylinder");
  p = {};
  p.motion = "wiggle";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "motion",
                      "press_hold_release, slide, roll, rotate, stick_slip, load_steps");
  p = {};
  p.indenter = "cone";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "indenter", "must be one of: sphere, line, punch");
  p = {};
  p.indenter = "none";  // only the extra contacts may be none
  EXPECT_CONFIG_ERROR(ValidateParams(p), "indenter", "must be one of: sphere, line, punch");
  p = {};
  p.extra[1].indenter = "cube";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "indenter_3", "must be one of: none, sphere, line, punch");
  p = {};
  p.extra[0].force_ratio = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "force_ratio_2",
                      "force_ratio_2 = -1: must be in [0, 100]");
  p = {};
  p.extra[2].offset_y_m = std::nan("");
  EXPECT_CONFIG_ERROR(ValidateParams(p), "offset_y_4_m", "must be finite");
  p = {};
  p.layout = "cylinder";
  p.radius_m = 0.01;  // 63 mm round, the array is 80 mm
  EXPECT_CONFIG_ERROR(ValidateParams(p), "radius_m",
                      "radius_m = 0.01: must be 0 or large enough that the array (cols × pitch_m) "
                      "fits on the circumference");
  p.radius_m = 0.013;  // 81.7 mm round
  EXPECT_NO_THROW(ValidateParams(p));
  p = {};
  p.coupling_ratio = 0.3;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "coupling_ratio",
                      "coupling_ratio = 0.3: must be in [0, 0.25)");
  p = {};
  p.coupling_ratio = 0.2;
  p.scan_ghost_ratio = 0.24;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "scan_ghost_ratio",
                      "4 × coupling_ratio + scan_ghost_ratio < 1");
  p = {};
  p.subsamples = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "subsamples", "subsamples = 0: must be in [1, 32]");
  p = {};
  p.dead_taxels = 257;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "dead_taxels",
                      "dead_taxels = 257: must be in 0..rows × cols");
  p = {};
  p.dead_taxels = 200;
  p.stuck_taxels = 100;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "stuck_taxels",
                      "stuck_taxels = 100: must be such that dead_taxels + stuck_taxels");
  p = {};
  p.rate_hz = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "rate_hz", "rate_hz = 0: must be finite and > 0 Hz");
  p = {};
  p.start_x_m = std::nan("");
  EXPECT_CONFIG_ERROR(ValidateParams(p), "start_x_m", "start_x_m = nan: must be finite");
  p = {};
  p.pitch_m = 1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "pitch_m", "pitch_m = 1: must be finite and < 1 m");
  p = {};
  p.baseline_counts = 4096;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "baseline_counts", "must be in [0, 4095] (12-bit ADC)");
  p = {};
  p.press_period_s = std::numeric_limits<double>::infinity();  // rejected since the rules moved
  EXPECT_CONFIG_ERROR(ValidateParams(p), "press_period_s", "must be finite and > 0 s");
  p = {};
  p.pitch_m = 0;  // every broken rule is reported; the first names the field
  p.noise_counts = -1;
  EXPECT_CONFIG_ERROR(
      ValidateParams(p), "pitch_m",
      "pitch_m = 0: must be finite and > 0 m; noise_counts = -1: must be in [0, 1000]");
}

TEST(TactileSimParams, ModelRejectsBadParamsToo) {
  TactileSimParams p;
  p.motion = "spin";
  EXPECT_CONFIG_ERROR(TactileSimModel model(p), "motion", "motion = \"spin\": must be one of:");
}

TEST(TactileSimParams, NamesAreUniqueAndTheDemoGraphsStillApply) {
  TactileSimParams p;
  ParamDescriber d;
  p.Visit(d);
  std::set<std::string> names;
  for (const auto& e : d.entries) {
    EXPECT_TRUE(names.insert(e.name).second) << e.name;
    EXPECT_FALSE(e.doc.empty()) << e.name;
  }
  for (const char* used : {"rows", "cols", "pitch_m", "rate_hz", "seed", "layout", "motion",
                           "indenter", "subsamples", "indenter_4", "offset_y_4_m"}) {
    EXPECT_TRUE(names.count(used)) << used;
  }
}

TEST(TactileSim, StageEmitsFramesAndTruthStampedWithTheClock) {
  TactileSimParams p;
  p.rate_hz = 500;
  p.sensor_id = 7;
  TactileSim sim(p);
  EXPECT_EQ(sim.period_ns(), 2'000'000);
  testing::StageHarness h(sim);
  h.Watch<TactileFrame>("frames");
  h.Watch<ContactTruth>("truth");
  for (int i = 0; i < 3; ++i) {
    h.SetTimeNs(1'000'000'000 + i * sim.period_ns());
    h.Process();
  }
  const auto frames = h.Drain<TactileFrame>("frames");
  const auto truths = h.Drain<ContactTruth>("truth");
  ASSERT_EQ(frames.size(), 3u);
  ASSERT_EQ(truths.size(), 3u);
  TactileSimModel model(p);  // the stage's time starts at its first frame
  TactileFrame frame;
  ContactTruth truth;
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(frames[i].seq, i);
    EXPECT_EQ(frames[i].stamp_ns, 1'000'000'000 + static_cast<std::int64_t>(i) * sim.period_ns());
    EXPECT_EQ(frames[i].origin_ns, frames[i].stamp_ns);
    EXPECT_EQ(frames[i].payload.rows, 16);
    EXPECT_EQ(frames[i].payload.sensor_id, 7u);
    EXPECT_EQ(frames[i].payload.unit, TactileUnit::kRawCounts);
    EXPECT_EQ(frames[i].payload.layout, TactileLayout::kFlat);
    EXPECT_EQ(truths[i].origin_ns, frames[i].origin_ns);
    model.Render(static_cast<double>(i) * 0.002, frame, truth);
    EXPECT_EQ(frames[i].payload.values, frame.values);
    EXPECT_EQ(truths[i].payload.count, truth.count);
    EXPECT_EQ(truths[i].payload.contacts[0].force_n, truth.contacts[0].force_n);
  }
  EXPECT_EQ(sim.model().TrueCalibration().gain, model.TrueCalibration().gain);
}

}  // namespace
}  // namespace vtp
