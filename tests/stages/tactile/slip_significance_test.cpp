// SlipSignificance on synthetic centroid tracks at 1.9 kHz: white noise of known σ, slides
// of known speed and onset.
#include "stages/tactile/slip_significance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/tactile/shear_slip.h"
#include "tests/testing/expect_config_error.h"

namespace vtp {
namespace {

constexpr double kRateHz = 1900;
constexpr std::int64_t kFrameNs = 526'316;  // 1 / 1.9 kHz

/// Frames of white noise σ (per axis) about a still point, then (from `onset_frame`) a
/// slide at `speed` along x; returns the first frame from the onset at which Ratio() > 1
/// (−1: none), and counts the frames before the onset at which it was.
int FirstDetection(SlipSignificance& s, std::mt19937_64& rng, double sigma_m, int onset_frame,
                   int frames, double speed_m_s, int& false_frames) {
  std::normal_distribution<double> noise(0, sigma_m);
  false_frames = 0;
  for (int k = 0; k < frames; ++k) {
    const std::int64_t t_ns = (k + 1) * kFrameNs;
    const double moved = k >= onset_frame ? speed_m_s * (k - onset_frame) / kRateHz : 0;
    s.Add(t_ns, 0.02 + moved + noise(rng), 0.03 + noise(rng), k < onset_frame);
    if (s.Ratio() <= 1) continue;
    if (k < onset_frame) {
      ++false_frames;
    } else {
      return k - onset_frame;
    }
  }
  return -1;
}

TEST(SlipSignificance, EstimatesTheNoiseAndRaisesNothingOnTwoMinutesOfIt) {
  // k = 7 (the sweep's): 228 000 frames of 5 µm noise, no frame above threshold; k = 3
  // over the same frames: many (the threshold is what keeps it quiet).
  for (const double k : {7.0, 3.0}) {
    SlipSignificance s(k, 0.5, 0.001);
    std::mt19937_64 rng(7);
    int false_frames = 0;
    const int first = FirstDetection(s, rng, 5e-6, 228'000, 228'000, 0, false_frames);
    EXPECT_EQ(first, -1);
    EXPECT_NEAR(s.noise_m(), 5e-6, 0.15e-6) << "k " << k;
    if (k == 7) {
      EXPECT_EQ(false_frames, 0);
    } else {
      EXPECT_GT(false_frames, 100);
    }
  }
}

TEST(SlipSignificance, FindsA5MmPerSecondStepWithin5MsAtTheCentroidsNoise) {
  // σ 3.4 µm (the sweep's slip contact, docs/accuracy.md), k = 7: 100 slides from 1 s of
  // stillness, the first frame of the slide at its onset; every one found within 10
  // frames of it (5.3 ms; the sweep's onsets at random phases: 4.83–4.95 ms). The
  // paper's 7.6 mm/s rule sees none.
  int worst = 0, missed = 0, false_total = 0;
  for (int trial = 0; trial < 100; ++trial) {
    SlipSignificance s(7, 0.5, 0.001);
    std::mt19937_64 rng(100 + trial);
    int false_frames = 0;
    const int first = FirstDetection(s, rng, 3.4e-6, 1900, 1900 + 40, 0.005, false_frames);
    false_total += false_frames;
    if (first < 0) {
      ++missed;
    } else {
      worst = std::max(worst, first);
    }
  }
  std::printf("[ measured ] 5 mm/s steps at 3.4 um: worst %d frames, missed %d\n", worst, missed);
  EXPECT_EQ(missed, 0);
  EXPECT_LE(worst, 10);
  EXPECT_EQ(false_total, 0);
}

TEST(SlipSignificance, TheMinimumSpeedHoldsOnANoiselessTrack) {
  // No noise: every slope is significant, so only slip_min_speed_m_s decides.
  for (const double speed : {0.0005, 0.002}) {
    SlipSignificance s(7, 0.5, 0.001);
    std::mt19937_64 rng(1);
    int false_frames = 0;
    const int first = FirstDetection(s, rng, 0, 200, 400, speed, false_frames);
    EXPECT_EQ(false_frames, 0);
    if (speed < 0.001) {
      EXPECT_EQ(first, -1) << speed;
    } else {
      EXPECT_GE(first, 0) << speed;
    }
  }
}

TEST(SlipSignificance, NotWarmUntilTheNoiseIsAveraged) {
  SlipSignificance s(7, 0.5, 0.001);
  for (int k = 0; k < SlipSignificance::kWarmFrames + 2; ++k) {  // 2: no difference yet
    EXPECT_EQ(s.Ratio(), 0) << k;
    s.Add((k + 1) * kFrameNs, 0.001 * k, 0, true);  // a fast slide, but not yet judged
  }
  EXPECT_TRUE(s.warm());
  s.Reset();
  EXPECT_FALSE(s.warm());
}

TEST(SlipSignificance, ShearSlipParamsNameTheField) {
  ShearSlipParams p;
  p.slip_noise_k = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "slip_noise_k", "must be");
  p = {};
  p.slip_min_speed_m_s = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "slip_min_speed_m_s", "must be");
  p = {};
  p.slip_noise_tau_s = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "slip_noise_tau_s", "must be");
}

}  // namespace
}  // namespace vtp
