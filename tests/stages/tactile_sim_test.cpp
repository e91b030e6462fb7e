#include "stages/sim/tactile_sim.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

struct Moments {
  double sum = 0, x = 0, y = 0;
};

Moments PressureMoments(const TactileFrame& f, double baseline) {
  Moments m;
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      const double w = std::max(0.0, f.at(r, c) - baseline);
      m.sum += w;
      m.x += w * c * f.pitch_m;
      m.y += w * r * f.pitch_m;
    }
  }
  return m;
}

TEST(TactileSimModel, NoiselessFrameMatchesTruthWhileHolding) {
  TactileSimParams p;
  p.noise_counts = 0;
  p.path_radius_m = 0.01;
  TactileSimModel model(p);
  TactileFrame frame;
  ContactTruth truth;
  // 0.5-1.0 s of a 2 s press cycle is the hold at peak force.
  for (double t = 0.55; t < 1.0; t += 0.1) {
    model.Render(t, frame, truth);
    ASSERT_EQ(truth.count, 1);
    EXPECT_DOUBLE_EQ(truth.contacts[0].force_n, p.peak_force_n);
    const Moments m = PressureMoments(frame, p.baseline_counts);
    ASSERT_GT(m.sum, 0);
    // Sampled at taxel centres, so the centroid is close but not exact (the tactile
    // issue integrates over each taxel's area).
    EXPECT_NEAR(m.x / m.sum, truth.contacts[0].x_m, 0.2 * p.pitch_m);
    EXPECT_NEAR(m.y / m.sum, truth.contacts[0].y_m, 0.2 * p.pitch_m);
    EXPECT_NEAR(m.sum / p.counts_per_n, p.peak_force_n, 0.1 * p.peak_force_n);
  }
}

TEST(TactileSimModel, RestPhaseHasNoContactAndBaselineCounts) {
  TactileSimParams p;
  p.noise_counts = 0;
  TactileSimModel model(p);
  TactileFrame frame;
  ContactTruth truth;
  model.Render(1.8, frame, truth);  // last quarter of the cycle: rest
  EXPECT_EQ(truth.count, 0);
  for (int i = 0; i < frame.size(); ++i) EXPECT_EQ(frame.values[static_cast<std::size_t>(i)], 100);
}

TEST(TactileSimModel, SameSeedSameFramesOtherSeedOtherFrames) {
  TactileSimParams p;
  TactileSimModel a(p), b(p);
  p.seed = 2;
  TactileSimModel c(p);
  TactileFrame fa, fb, fc;
  ContactTruth truth;
  bool differs = false;
  for (int i = 0; i < 10; ++i) {
    a.Render(i * 0.01, fa, truth);
    b.Render(i * 0.01, fb, truth);
    c.Render(i * 0.01, fc, truth);
    EXPECT_EQ(fa.values, fb.values);
    differs = differs || fa.values != fc.values;
  }
  EXPECT_TRUE(differs);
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

TEST(TactileSimParams, ValidateNamesTheField) {
  TactileSimParams p;
  p.rows = 0;
  try {
    p.Validate();
    FAIL() << "rows = 0 accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "rows");
    EXPECT_NE(std::string(e.what()).find("1..32"), std::string::npos);
  }
  p = TactileSimParams{};
  p.rate_hz = 0;
  EXPECT_THROW(p.Validate(), ConfigError);
}

TEST(TactileSim, StageEmitsFramesAndTruthStampedWithTheClock) {
  TactileSimParams p;
  p.rate_hz = 500;
  TactileSim sim(p);
  EXPECT_EQ(sim.period_ns(), 2'000'000);
  testing::StageHarness h(sim);
  h.Watch<TactileFrame>("frames");
  h.Watch<ContactTruth>("truth");
  for (int i = 0; i < 3; ++i) {
    h.SetTimeNs(i * sim.period_ns());
    h.Process();
  }
  const auto frames = h.Drain<TactileFrame>("frames");
  const auto truths = h.Drain<ContactTruth>("truth");
  ASSERT_EQ(frames.size(), 3u);
  ASSERT_EQ(truths.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(frames[i].seq, i);
    EXPECT_EQ(frames[i].stamp_ns, static_cast<std::int64_t>(i) * sim.period_ns());
    EXPECT_EQ(frames[i].origin_ns, frames[i].stamp_ns);
    EXPECT_EQ(frames[i].payload.rows, 16);
    EXPECT_EQ(truths[i].origin_ns, frames[i].origin_ns);
  }
}

}  // namespace
}  // namespace vtp
