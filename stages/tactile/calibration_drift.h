#pragma once
/// @file
/// BaselineDrift: the per-taxel baseline of TaxelCalibrator, following slow drift.
///
/// Drift is modelled as a level bᵢ and a rate sᵢ (counts/s): a slowly changing offset is
/// linear over the minutes of a grasp (a first-order follower lags a drift rate r by r·τ
/// for ever: docs/tactile.md#why-these-defaults-and-what-was-tried).
///
///  - Free taxels: a critically damped level-and-rate (α–β) tracker with both poles at
///    1 − α, α = 1 − e^(−dt/τ): bᵢ += sᵢ·dt; e = counts − bᵢ; bᵢ += (2α − α²)·e;
///    sᵢ += α²·e/dt. A constant rate is followed without lag; a load that builds up over
///    less than about τ is not.
///  - Held taxels (in or next to a contact): the level is extrapolated with the rate
///    learned while free, bᵢ += sᵢ·dt, and the load dᵢ = counts − bᵢ is not followed.
///    A held taxel whose load is faint (fitted level below 2·threshold, i.e. the rim next
///    to a contact, often not loaded at all) is also fitted, over the frames of its hold,
///    with a line dᵢ(t) = L + ρ·(t − t_hold); ρ, shrunk by T²/(T² + τ²) for a hold of
///    length T (a change faster than τ is a load, not drift), corrects its baseline:
///    the constant faint load L is kept and the drift under it removed. The weight on the
///    correction falls linearly from 1 at a fitted level of 1·threshold to 0 at
///    2·threshold, so a loaded taxel (whose load changes would read as a rate) is only
///    extrapolated. When the hold ends the correction and its rate are kept.
///
/// Drift is slow, so the tracker steps one eighth of the taxels per frame, each on the
/// mean of its last 8 frames (held, in contact or skipped if it was in any of them).
/// Allocates in the constructor only.

#include <cstdint>
#include <span>
#include <vector>

namespace vtp {

class BaselineDrift {
 public:
  explicit BaselineDrift(int taxels);

  /// Starts from these levels, rates zero and no holds.
  void Reset(std::span<const double> baseline_counts);

  /// One frame: `hold` 1 where the taxel is in or next to a contact, `core` 1 where it is
  /// in contact itself (its frames do not enter the rim fit), `skip` 1 where the reading
  /// is not to be used (dead, NaN, saturated: everything about that taxel stays); `sign`
  /// the loaded direction and `threshold` the contact threshold (counts) per taxel.
  void Update(std::span<const float> raw_counts, std::span<const std::uint8_t> hold,
              std::span<const std::uint8_t> core, std::span<const std::uint8_t> skip,
              std::span<const float> sign, std::span<const float> threshold, double dt_s,
              double tau_s);

  /// The baseline as the next frame should subtract it (with the faint-hold correction).
  std::span<const float> baseline_f() const { return baseline_f_; }
  std::span<const double> level_counts() const { return level_; }
  std::span<const double> rate_counts_per_s() const { return rate_; }

 private:
  struct Fit {  // sums over a hold's rim frames: x = time since the hold began, d = counts − b
    double hold_start_s = -1;  // the hold they belong to
    double n = 0, x = 0, xx = 0, d = 0, xd = 0;
  };

  void FitRim(std::size_t i, float counts, float frames, float sign, float threshold, double tau_s);

  double now_s_ = 0;  // time of the current frame since Reset
  std::vector<double> level_;
  std::vector<double> rate_;
  std::vector<double> hold_start_s_;     // when the taxel's hold began
  std::vector<double> correction_rate_;  // the rim fit's drift rate, 0 when not holding
  std::vector<float> baseline_f_;
  std::vector<std::uint8_t> holding_;
  std::vector<Fit> fits_;
  std::vector<float> sum_counts_;  // since the taxel's last step
  std::vector<float> mean_counts_;
  std::vector<std::uint8_t> hold_any_, core_any_, skip_any_;
  std::vector<double> chunk_dt_s_;  // time since each chunk's last step
  std::vector<int> chunk_frames_;
  std::uint64_t frame_ = 0;
  double gain_step_s_ = -1, gain_tau_s_ = -1, gain_alpha_ = 0;  // α for the last step and τ
};

}  // namespace vtp
