#pragma once
/// @file
/// FitOnset: the onset-aware slip statistic (SlipSignificance's `kOnset` test). A contact
/// that starts to slip was still before: its centroid is a constant c until an onset τ
/// and c + v (t − τ) after it — a broken line, its kink at τ. For each candidate onset
/// (each held sample but the oldest, as the kink; the frames after it moving) the
/// least-squares fit of that hinge, per axis (c and v free),
///   x_k = c + v h_k,  h_k = max(0, t_k − t_τ),
/// anchors the slope's intercept at the stick level the frames before τ show, where a
/// free-intercept slope over the same frames (SlipSignificance's windows) spends one of
/// them on it. The slope's noise is σ / sqrt(S_hh), S_hh = Σ (h − h̄)² over all the frames
/// held: for m moving frames of a 64-frame window ≈ Δt² m³ / 3, against Δt² m³ / 12 for a
/// free line over the same m frames, so the same speed reaches the same significance in
/// 0.63× the frames. The statistic is |v̂_τ| / max(k σ_v(τ), min_speed), maximised over τ
/// (the generalized likelihood ratio of "still, then moving from τ" against "still", σ
/// known). The maximum over ~60 correlated onsets crosses a level more often than the
/// windows' on white noise; on the accuracy sweep's holds it peaked at 6.63 σ
/// (docs/accuracy.md). With the oldest frame alone before the kink the fit is the free
/// line over the whole window: a slide older than the window is still seen. A kink with
/// few frames after it answers fast slides soonest but also reads a one-frame centroid
/// jump as motion: SlipSignificance tests from 5 on. O(frames) per call from running
/// sums; never allocates.

#include "stages/tactile/slip_velocity.h"

namespace vtp {

struct OnsetFit {
  double ratio = 0;       ///< max over τ of |v̂_τ| / max(k σ_v(τ), min_speed)
  int moving_frames = 0;  ///< at that τ: the frames after the kink
  double speed_m_s = 0;   ///< at that τ: |v̂_τ|
};

/// The hinge fits over the samples `positions` holds, the kink at each sample of age
/// min_moving_frames .. size() − 1 (age 0 the newest); σ the centroid's noise per frame
/// and axis (m). Ratio 0 with fewer than min_moving_frames + 1 samples or σ and
/// min_speed both 0.
OnsetFit FitOnset(const SlipVelocityEstimator& positions, double sigma_m, double k,
                  double min_speed_m_s, int min_moving_frames = 1);

}  // namespace vtp
