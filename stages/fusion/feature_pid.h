#pragma once
/// @file
/// FeaturePid: the four-channel PID of the tactile servo (visuo-tactile framework paper),
/// one independent loop per feature [x, y, force, orientation] with diagonal gains.
///
///   u = kp·e + I + kd·ẏ_f,   e = y − r (measured minus set point),
///   I ← clamp(I + ki·e·dt, ±integral_limit)   (skipped while u is saturated in e's sign),
///   ẏ_f ← ẏ_f + dt/(τ + dt)·(Δy/dt − ẏ_f)     (first-order filter, time constant τ),
///   u ← clamp(u, ±output_limit).
///
/// The derivative acts on the measurement, not the error, so a set-point step gives no
/// kick. dt comes from the stamps the caller passes (message origin times), never from a
/// clock. A channel with a measurement period (the orientation of a line contact, π)
/// wraps its measurement differences into (−period/2, period/2]. The first sample after
/// construction, Reset() or a gap longer than max_dt_s has no dt: it gives the P term only.

#include <cstdint>

#include <Eigen/Core>

namespace vtp {

struct FeaturePidParams {
  Eigen::Vector4d kp = Eigen::Vector4d::Zero();
  Eigen::Vector4d ki = Eigen::Vector4d::Zero();
  Eigen::Vector4d kd = Eigen::Vector4d::Zero();
  /// |I| limit per channel, in output units (the clamp anti-windup).
  Eigen::Vector4d integral_limit = Eigen::Vector4d::Constant(1e300);
  /// |u| limit per channel, in output units.
  Eigen::Vector4d output_limit = Eigen::Vector4d::Constant(1e300);
  /// Measurement period per channel for wrapped differences; 0: not periodic.
  Eigen::Vector4d measurement_period = Eigen::Vector4d::Zero();
  double derivative_filter_s = 0;  ///< τ of the derivative's low-pass; 0: unfiltered
  double max_dt_s = 0.1;           ///< a longer gap between samples restarts the loop
};

/// Wraps `x` into (−period/2, period/2].
double WrapHalfOpen(double x, double period);

class FeaturePid {
 public:
  explicit FeaturePid(const FeaturePidParams& p = {}) : p_(p) {}

  /// One step at `stamp_ns` with error e = y − r and measurement y. Returns u. A stamp
  /// not after the previous one (duplicate or out of order) returns the previous output
  /// unchanged and sets stale_sample().
  Eigen::Vector4d Update(const Eigen::Vector4d& error, const Eigen::Vector4d& measurement,
                         std::int64_t stamp_ns);
  /// Forgets integral, derivative and the previous sample (contact lost, contact changed).
  void Reset();

  const FeaturePidParams& params() const { return p_; }
  void set_params(const FeaturePidParams& p) { p_ = p; }
  const Eigen::Vector4d& integral() const { return integral_; }
  const Eigen::Vector4d& derivative() const { return derivative_; }
  const Eigen::Vector4d& output() const { return output_; }
  /// Channels whose output was clamped at the last step.
  const Eigen::Matrix<bool, 4, 1>& saturated() const { return saturated_; }
  bool stale_sample() const { return stale_sample_; }

 private:
  FeaturePidParams p_;
  bool has_previous_ = false;
  std::int64_t previous_ns_ = 0;
  Eigen::Vector4d previous_measurement_ = Eigen::Vector4d::Zero();
  Eigen::Vector4d integral_ = Eigen::Vector4d::Zero();
  Eigen::Vector4d derivative_ = Eigen::Vector4d::Zero();
  Eigen::Vector4d output_ = Eigen::Vector4d::Zero();
  Eigen::Matrix<bool, 4, 1> saturated_ = Eigen::Matrix<bool, 4, 1>::Constant(false);
  bool stale_sample_ = false;
};

}  // namespace vtp
