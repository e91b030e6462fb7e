// The onset-aware slip statistic (FitOnset; SlipSignificance's kOnset test) on synthetic
// centroid tracks at 1.9 kHz: noiseless hinges (the fit's algebra), white noise of known σ
// (its false-alarm level) and 5 mm/s steps at random phases of the frame clock (its
// delay), each against the free-intercept windows (kWindows) on the same tracks.
#include "stages/tactile/slip_onset.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/tactile/shear_slip.h"
#include "stages/tactile/slip_significance.h"
#include "tests/testing/expect_config_error.h"

namespace vtp {
namespace {

constexpr double kRateHz = 1900;
constexpr std::int64_t kFrameNs = 526'316;  // 1 / 1.9 kHz
constexpr double kFrameS = kFrameNs * 1e-9;
constexpr double kOnsetK = 7;  // the sweep's slip_noise_k for both tests (docs/accuracy.md)

TEST(SlipOnset, TheHingeFitRecoversTheOnsetAndTheSpeedOfANoiselessTrack) {
  // Still at (20, 30) mm, then from the sample at `still` frames on at 5 mm/s along 30°.
  for (const int moving : {1, 3, 9, 40, 63}) {
    SlipVelocityEstimator track(SlipVelocityEstimator::kMaxFrames);
    const int still = SlipVelocityEstimator::kMaxFrames - moving;
    const double c = std::cos(0.5236), s = std::sin(0.5236);
    for (int k = 0; k < SlipVelocityEstimator::kMaxFrames; ++k) {
      const double moved = k >= still ? 0.005 * (k - (still - 1)) * kFrameS : 0;
      track.Add((k + 1) * kFrameNs, 0.02 + moved * c, 0.03 + moved * s);
    }
    // No noise but a nominal σ (1 nm, no minimum speed): the ratio is the data's
    // correlation with the hinge, largest at the true kink, where the fit is exact.
    const OnsetFit fit = FitOnset(track, 1e-9, 7, 1e-12);
    EXPECT_EQ(fit.moving_frames, moving);
    EXPECT_NEAR(fit.speed_m_s, 0.005, 1e-9) << moving;
    EXPECT_GT(fit.ratio, 1) << moving;
  }
}

TEST(SlipOnset, ASlideOlderThanTheWindowIsStillSeenAtItsSpeed) {
  // Moving over every frame held: the kink at the oldest sample is the free line.
  SlipVelocityEstimator track(SlipVelocityEstimator::kMaxFrames);
  for (int k = 0; k < 200; ++k) track.Add((k + 1) * kFrameNs, 0.02 + 0.002 * k * kFrameS, 0.03);
  const OnsetFit exact = FitOnset(track, 1e-9, 7, 1e-12);
  EXPECT_EQ(exact.moving_frames, SlipVelocityEstimator::kMaxFrames - 1);
  EXPECT_NEAR(exact.speed_m_s, 0.002, 1e-9);
  // At 5 µm noise a 2 mm/s slide stays significant (and above the 1 mm/s minimum).
  EXPECT_GT(FitOnset(track, 5e-6, 7, 0.001).ratio, 1);
}

TEST(SlipOnset, FewerSamplesThanTheKinkNeedsGiveNothing) {
  SlipVelocityEstimator track(SlipVelocityEstimator::kMaxFrames);
  EXPECT_EQ(FitOnset(track, 1e-6, 7, 0.001).ratio, 0);
  track.Add(kFrameNs, 0.02, 0.03);
  EXPECT_EQ(FitOnset(track, 1e-6, 7, 0.001).ratio, 0);
  track.Add(2 * kFrameNs, 0.021, 0.03);  // two: one kink, one moving frame
  EXPECT_GT(FitOnset(track, 1e-6, 7, 0.001).ratio, 1);
  EXPECT_EQ(FitOnset(track, 1e-6, 7, 0.001, 2).ratio, 0);
}

TEST(SlipOnset, AOneFrameJumpScoresLessWhenTheFewestMovingFramesAreFive) {
  // Still, then the newest centroid 8 σ off (a rim taxel joining for a frame): with one
  // moving frame the hinge reads it as a slide of 8 σ, with five as 8 · 5 / sqrt(Σ h²)
  // ≈ 5.4 σ (SlipSignificance's kOnsetMinMovingFrames).
  const double sigma_m = 5e-6;
  SlipVelocityEstimator track(SlipVelocityEstimator::kMaxFrames);
  for (int k = 0; k < SlipVelocityEstimator::kMaxFrames; ++k) {
    const double jump = k + 1 == SlipVelocityEstimator::kMaxFrames ? 8 * sigma_m : 0;
    track.Add((k + 1) * kFrameNs, 0.02 + jump, 0.03);
  }
  const double one = FitOnset(track, sigma_m, 1, 1e-12, 1).ratio;
  const double five =
      FitOnset(track, sigma_m, 1, 1e-12, SlipSignificance::kOnsetMinMovingFrames).ratio;
  std::printf(
      "[ measured ] an 8 sigma one-frame jump: %.2f sigma from 1 moving frame, %.2f from %d\n", one,
      five, SlipSignificance::kOnsetMinMovingFrames);
  EXPECT_NEAR(one, 8, 0.1);
  EXPECT_LT(five, 0.7 * one);
  EXPECT_GT(five, 0.5 * one);
}

/// Over `frames` of white noise σ per axis about a still point: the largest Ratio() at
/// k = 1 and no minimum speed (the statistic itself, |v̂| / σ_v maximised over the test's
/// slopes), and the frames at which it exceeds 4.
struct NoisePeak {
  double peak = 0;
  int above_4 = 0;
};
NoisePeak OverNoise(SlipSignificance::Test test, double sigma_m, int frames, std::uint64_t seed) {
  SlipSignificance s(1, 0.5, 1e-12, test);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, sigma_m);
  NoisePeak out;
  for (int k = 0; k < frames; ++k) {
    s.Add((k + 1) * kFrameNs, 0.02 + noise(rng), 0.03 + noise(rng), true);
    const double r = s.Ratio();
    out.peak = std::max(out.peak, r);
    if (r > 4) ++out.above_4;
  }
  return out;
}

TEST(SlipOnset, OnTwoMinutesOfWhiteNoiseItStaysBelowItsKAndCrossesMoreOftenThanTheWindows) {
  // 228 000 frames (2 min at 1.9 kHz) of 5 µm noise: the onset statistic's peak stays
  // below k (no false start), and it exceeds 4 on more frames than the windows' — the
  // maximum over ~59 onsets is over more tests than 4 windows'.
  const NoisePeak onset = OverNoise(SlipSignificance::Test::kOnset, 5e-6, 228'000, 7);
  const NoisePeak windows = OverNoise(SlipSignificance::Test::kWindows, 5e-6, 228'000, 7);
  std::printf(
      "[ measured ] 228000 noise frames: peak onset %.3f, windows %.3f; frames above 4: "
      "onset %d, windows %d\n",
      onset.peak, windows.peak, onset.above_4, windows.above_4);
  EXPECT_LT(onset.peak, kOnsetK);
  EXPECT_GT(onset.above_4, windows.above_4);
  EXPECT_GT(onset.above_4, 0);  // not a statistic that never moves
}

/// 5 mm/s steps after 1 s of stillness, the onset at a random phase of the frame clock;
/// the delay (ms) from the onset to the first frame with Ratio() > 1, sorted (NaN: missed
/// within 40 frames). Counts frames above 1 before the onset in `false_frames`.
std::vector<double> StepDelays(SlipSignificance::Test test, double k, double sigma_m,
                               int& false_frames) {
  std::vector<double> delays;
  false_frames = 0;
  for (int trial = 0; trial < 100; ++trial) {
    SlipSignificance s(k, 0.5, 0.001, test);
    std::mt19937_64 rng(100 + trial);
    std::normal_distribution<double> noise(0, sigma_m);
    const double onset_frame = 1900 + std::uniform_real_distribution<double>(0, 1)(rng);
    double delay = std::nan("");
    for (int f = 0; f < 1900 + 40; ++f) {
      const double moved = f > onset_frame ? 0.005 * (f - onset_frame) / kRateHz : 0;
      s.Add((f + 1) * kFrameNs, 0.02 + moved + noise(rng), 0.03 + noise(rng), f < 1900);
      if (s.Ratio() <= 1) continue;
      if (f < onset_frame) {
        ++false_frames;
        continue;
      }
      delay = 1e3 * (f - onset_frame) / kRateHz;
      break;
    }
    delays.push_back(delay);
  }
  std::sort(delays.begin(), delays.end());
  return delays;
}

TEST(SlipOnset, FindsA5MmPerSecondStepSoonerThanTheWindows) {
  // σ 3.4 µm (the sweep's slip contact on the default sensor) and 5 µm (the mismatched
  // sensor's, docs/accuracy.md), both tests at k 7 (the sweep's): 100 steps at random
  // phases each, every one found within 5 ms at 3.4 µm, the median within 5 ms at 5 µm,
  // the onset test's median ahead of the windows' by more than 0.4 ms.
  for (const double sigma_m : {3.4e-6, 5e-6}) {
    int onset_false = 0, windows_false = 0;
    const auto onset = StepDelays(SlipSignificance::Test::kOnset, kOnsetK, sigma_m, onset_false);
    const auto windows =
        StepDelays(SlipSignificance::Test::kWindows, kOnsetK, sigma_m, windows_false);
    std::printf(
        "[ measured ] 5 mm/s steps at %.1f um, k %.1f: onset median %.2f worst %.2f ms, windows "
        "median %.2f worst %.2f ms\n",
        sigma_m * 1e6, kOnsetK, onset[50], onset.back(), windows[50], windows.back());
    EXPECT_EQ(onset_false, 0);
    EXPECT_EQ(windows_false, 0);
    EXPECT_FALSE(std::isnan(onset.back()));  // NaN sorts last: none missed
    // Within 5 ms at the default sensor's noise; at the mismatched sensor's the median.
    EXPECT_LE(sigma_m < 4e-6 ? onset.back() : onset[50], 5.0) << sigma_m;
    EXPECT_LE(onset.back(), 1e3 * 11 / kRateHz) << sigma_m;  // 11 frames
    EXPECT_LT(onset[50], windows[50] - 0.4) << sigma_m;
  }
}

TEST(SlipOnset, ShearSlipParamsNameTheTest) {
  ShearSlipParams p;
  EXPECT_EQ(p.slip_noise_test, "windows");  // the default: the existing test
  p.slip_noise_test = "cusum";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "slip_noise_test", "windows");
  p.slip_noise_test = "onset";
  ValidateParams(p);
}

}  // namespace
}  // namespace vtp
