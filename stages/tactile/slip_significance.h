#pragma once
/// @file
/// SlipSignificance: is a contact's centroid moving, judged against its own noise? The
/// paper's rule (ShearSlip's slip_dr_m) is one fixed speed; a contact's centroid noise
/// varies tenfold with its size, load and the array (docs/accuracy.md: 3–5 µm per frame
/// for an 8 mm sphere at 1.2 N on 16×16, ~33 µm for a cup's wall at 0.55 N on 21 taxels).
///
/// Per sample: the least-squares slope v_N of the last N centroids for N = 8, 16, 32, 64
/// (the windows held so far), and the centroid's noise σ from its second differences —
/// x_k − 2 x_(k−1) + x_(k−2) does not see a constant velocity and has variance 6 σ² for
/// white noise — averaged with time constant `noise_tau_s` while the contact is steady (pooled over
/// x and y; a rim taxel that flickers raises it, which is what it should do). A window's threshold
/// is max(k · σ_v(N), min_speed), σ_v(N) = σ · sqrt(12 / (N (N² − 1))) / Δt its slope's
/// noise; Ratio() is the largest |v_N| / threshold over the windows. The short window
/// answers a fast slip within a few frames, the long ones find slow slips that the short
/// window's noise hides. For no false start over M frames of white noise k ≈
/// sqrt(2 ln (M · windows)) (the speed's magnitude is Rayleigh): 5.5 for 10 sensors ×
/// 60 s at 1.9 kHz. Fixed capacity; never allocates.
///
/// Test::kOnset replaces the windows by the onset-aware fit (slip_onset.h): the slope
/// after a kink at each candidate onset in the last 64 frames, its intercept anchored at
/// the stick level before it, against max(k σ_v(τ), min_speed); Ratio() the largest over
/// the onsets. Same noise estimate, same warm-up.

#include <array>
#include <cstdint>

#include "stages/tactile/slip_velocity.h"

namespace vtp {

class SlipSignificance {
 public:
  static constexpr std::array<int, 4> kWindows = {8, 16, 32, 64};
  /// kWindows: free-intercept slopes over kWindows; kOnset: the onset-aware hinge fit.
  enum class Test : std::uint8_t { kWindows, kOnset };
  /// kOnset: the fewest frames after a candidate onset that are tested. A one-frame
  /// centroid jump d (a rim taxel's) scores d / σ with one moving frame, 0.67 d / σ with
  /// five; the mismatched sensor's holds peaked at such jumps (docs/accuracy.md). A slide
  /// at 5 mm/s is found after ~9 frames, and a fast one fits a kink before its onset
  /// too (50 mm/s steps on the sweep: within 1.3 ms).
  static constexpr int kOnsetMinMovingFrames = 5;

  SlipSignificance(double k, double noise_tau_s, double min_speed_m_s, Test test = Test::kWindows);

  void Reset();
  /// Adds a centroid; stamps must increase (the caller checks). Its second difference
  /// joins the noise average only when `steady` (ShearSlip: touching, the load settled —
  /// a press's growing rim would read as noise for noise_tau_s after it).
  void Add(std::int64_t t_ns, double x_m, double y_m, bool steady);
  /// True once the noise has been averaged over `kWarmFrames` second differences.
  bool warm() const { return differences_ >= kWarmFrames; }
  /// The largest |v_N| / threshold_N over the windows held; 0 until warm.
  double Ratio() const;
  /// The centroid's noise per frame and axis (m), as estimated.
  double noise_m() const;

  static constexpr int kWarmFrames = 64;

 private:
  double WindowsRatio() const;

  double k_;
  double noise_tau_s_;
  double min_speed_m_s_;
  Test test_;
  SlipVelocityEstimator positions_{SlipVelocityEstimator::kMaxFrames};
  double second_difference_sq_ = 0;  // mean of (d²x² + d²y²) / 2, m²
  int differences_ = 0;
  std::int64_t last_t_ns_ = 0;
  double x1_ = 0, y1_ = 0, x2_ = 0, y2_ = 0;  // the previous two centroids
  int held_ = 0;
};

}  // namespace vtp
