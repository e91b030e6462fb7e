#pragma once
/// @file
/// SlipVelocityEstimator: a contact centroid's velocity as the least-squares slope of its
/// last N positions against their timestamps (the message stamps, not frame counts, so a
/// dropped or late frame does not bias it). For white position noise σ at a frame period
/// T the slope's noise is σ/T · sqrt(12 / (N(N² − 1))) (0.054 σ/T for N = 16), and a
/// velocity step is fully seen after N frames, half of it after about N/2. Fixed
/// capacity; never allocates.

#include <array>
#include <cstdint>

namespace vtp {

class SlipVelocityEstimator {
 public:
  static constexpr int kMaxFrames = 64;

  /// Slope over the last `frames` (2..kMaxFrames) samples.
  explicit SlipVelocityEstimator(int frames = 16);

  void Reset() { size_ = 0; }
  /// Adds a sample; stamps must increase (the caller checks).
  void Add(std::int64_t t_ns, double x_m, double y_m);
  int size() const { return size_; }
  bool full() const { return size_ == frames_; }

  /// Least-squares slope over the samples held (m/s); zero with fewer than two.
  void Velocity(double& vx_m_s, double& vy_m_s) const { VelocityOver(size_, vx_m_s, vy_m_s); }
  /// The same over the newest min(frames, size()) samples.
  void VelocityOver(int frames, double& vx_m_s, double& vy_m_s) const;
  /// Mean interval between the samples held, s (0 with fewer than two).
  double mean_interval_s() const { return MeanIntervalOver(size_); }
  /// The same over the newest min(frames, size()) samples.
  double MeanIntervalOver(int frames) const;
  /// The sample `age` frames back (0: the newest; 0 <= age < size()).
  void SampleAt(int age, std::int64_t& t_ns, double& x_m, double& y_m) const;

 private:
  struct Sample {
    std::int64_t t_ns = 0;
    double x_m = 0;
    double y_m = 0;
  };
  const Sample& At(int age) const;  // age 0: newest

  int frames_;
  int size_ = 0;
  int newest_ = -1;
  std::array<Sample, kMaxFrames> samples_{};
};

}  // namespace vtp
