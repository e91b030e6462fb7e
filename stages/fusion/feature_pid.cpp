#include "stages/fusion/feature_pid.h"

#include <algorithm>
#include <cmath>

namespace vtp {

double WrapHalfOpen(double x, double period) {
  if (!(period > 0)) return x;
  // r in [0, period): then map to (−period/2, period/2].
  double r = std::fmod(x + 0.5 * period, period);
  if (r < 0) r += period;
  double wrapped = r - 0.5 * period;
  if (wrapped <= -0.5 * period) wrapped += period;
  return wrapped;
}

void FeaturePid::Reset() {
  has_previous_ = false;
  integral_.setZero();
  derivative_.setZero();
  output_.setZero();
  saturated_.setConstant(false);
  stale_sample_ = false;
}

Eigen::Vector4d FeaturePid::Update(const Eigen::Vector4d& error, const Eigen::Vector4d& measurement,
                                   std::int64_t stamp_ns) {
  stale_sample_ = false;
  double dt = 0;
  if (has_previous_) {
    if (stamp_ns <= previous_ns_) {
      stale_sample_ = true;
      return output_;
    }
    dt = 1e-9 * static_cast<double>(stamp_ns - previous_ns_);
    if (dt > p_.max_dt_s) {  // a gap: the old integral and derivative no longer apply
      Reset();
      dt = 0;
    }
  }
  for (int i = 0; i < 4; ++i) {
    if (dt > 0) {
      const double dy =
          WrapHalfOpen(measurement[i] - previous_measurement_[i], p_.measurement_period[i]);
      const double raw = dy / dt;
      const double a = dt / (p_.derivative_filter_s + dt);
      derivative_[i] += a * (raw - derivative_[i]);
      // Conditional integration: no further integration into a saturated output.
      const bool pushing_out = saturated_[i] && (error[i] * output_[i] > 0);
      if (!pushing_out) {
        integral_[i] = std::clamp(integral_[i] + p_.ki[i] * error[i] * dt, -p_.integral_limit[i],
                                  p_.integral_limit[i]);
      }
    }
    const double u = p_.kp[i] * error[i] + integral_[i] + p_.kd[i] * derivative_[i];
    const double limited = std::clamp(u, -p_.output_limit[i], p_.output_limit[i]);
    saturated_[i] = limited != u;
    output_[i] = limited;
  }
  has_previous_ = true;
  previous_ns_ = stamp_ns;
  previous_measurement_ = measurement;
  return output_;
}

}  // namespace vtp
