#pragma once
/// @file
/// ContactNoiseEstimator: the noise of a calibrated array at rest, from its first
/// contact-free frames, for ContactFeatures' noise-derived threshold.
///
/// A frame counts as contact-free when its largest value is at most
/// max(floor, kRejectK · σ_f), where σ_f = 1.4826 · median |p| is the frame's own robust
/// (median absolute deviation) noise estimate: a contact covering less than half of the
/// array barely moves the median but stands far above 6 σ_f. The estimate is the RMS
/// about zero of the accepted frames' values, σ = sqrt(Σ p² / n). Calibrated pressure is
/// zero at rest, so a residual per-taxel offset counts as noise here, which is what a
/// threshold against zero must allow for. Allocates only at construction.

#include <span>
#include <vector>

namespace vtp {

class ContactNoiseEstimator {
 public:
  /// A frame whose peak exceeds this many of its own robust σ holds a contact.
  static constexpr double kRejectK = 6.0;

  /// Estimates from `frames` contact-free frames of up to `max_taxels` taxels.
  ContactNoiseEstimator(int frames, int max_taxels);

  /// Offers one frame; true if it was accepted. Once `frames` were accepted the estimate
  /// is frozen and further frames are ignored (false).
  bool Offer(std::span<const float> values, double floor_pa);

  /// True once `frames` contact-free frames were accepted.
  bool done() const { return accepted_ >= frames_; }
  int accepted() const { return accepted_; }
  /// The estimate so far (0 before the first accepted frame).
  double std_pa() const;
  void Reset();

 private:
  int frames_;
  int accepted_ = 0;
  double sum_squares_ = 0;
  double values_ = 0;
  std::vector<float> scratch_;
};

}  // namespace vtp
