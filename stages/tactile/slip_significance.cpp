#include "stages/tactile/slip_significance.h"

#include <algorithm>
#include <cmath>

#include "pipeline/check.h"
#include "stages/tactile/slip_onset.h"

namespace vtp {

SlipSignificance::SlipSignificance(double k, double noise_tau_s, double min_speed_m_s, Test test)
    : k_(k), noise_tau_s_(noise_tau_s), min_speed_m_s_(min_speed_m_s), test_(test) {
  VTP_CHECK(k >= 0 && noise_tau_s > 0 && min_speed_m_s >= 0);
}

void SlipSignificance::Reset() {
  positions_.Reset();
  second_difference_sq_ = 0;
  differences_ = 0;
  held_ = 0;
}

void SlipSignificance::Add(std::int64_t t_ns, double x_m, double y_m, bool steady) {
  if (held_ >= 2 && steady) {
    const double dx = x_m - 2 * x1_ + x2_;
    const double dy = y_m - 2 * y1_ + y2_;
    const double d2 = 0.5 * (dx * dx + dy * dy);
    ++differences_;
    // A running mean until the average spans noise_tau_s, then an exponential average.
    const double dt_s = static_cast<double>(t_ns - last_t_ns_) * 1e-9;
    const double alpha = std::max(1.0 / differences_, std::min(1.0, dt_s / noise_tau_s_));
    second_difference_sq_ += alpha * (d2 - second_difference_sq_);
  }
  x2_ = x1_;
  y2_ = y1_;
  x1_ = x_m;
  y1_ = y_m;
  held_ = std::min(held_ + 1, 2);
  last_t_ns_ = t_ns;
  positions_.Add(t_ns, x_m, y_m);
}

double SlipSignificance::noise_m() const { return std::sqrt(second_difference_sq_ / 6); }

double SlipSignificance::Ratio() const {
  if (!warm()) return 0;
  if (test_ == Test::kOnset) {
    return FitOnset(positions_, noise_m(), k_, min_speed_m_s_, kOnsetMinMovingFrames).ratio;
  }
  return WindowsRatio();
}

double SlipSignificance::WindowsRatio() const {
  const double sigma_m = noise_m();
  double ratio = 0;
  for (const int n : kWindows) {
    if (positions_.size() < n) break;
    const double interval_s = positions_.MeanIntervalOver(n);
    if (!(interval_s > 0)) continue;
    const double nd = n;
    const double slope_sd = sigma_m * std::sqrt(12 / (nd * (nd * nd - 1))) / interval_s;
    const double threshold = std::max(k_ * slope_sd, min_speed_m_s_);
    if (!(threshold > 0)) continue;
    double vx = 0, vy = 0;
    positions_.VelocityOver(n, vx, vy);
    ratio = std::max(ratio, std::hypot(vx, vy) / threshold);
  }
  return ratio;
}

}  // namespace vtp
