#include "stages/sim/tactile_sim.h"

#include <algorithm>
#include <cmath>

namespace vtp {

void TactileSimParams::Validate() const {
  Require(rows >= 1 && rows <= 32, "rows", rows, "must be 1..32");
  Require(cols >= 1 && cols <= 32, "cols", cols, "must be 1..32");
  Require(pitch_m > 0 && pitch_m < 1, "pitch_m", pitch_m, "must be in (0, 1) m");
  Require(rate_hz > 0 && rate_hz <= 1e6, "rate_hz", rate_hz, "must be in (0, 1e6] Hz");
  Require(noise_counts >= 0, "noise_counts", noise_counts, "must be >= 0");
  Require(counts_per_n > 0, "counts_per_n", counts_per_n, "must be > 0");
  Require(peak_force_n >= 0, "peak_force_n", peak_force_n, "must be >= 0");
  Require(contact_radius_m > 0, "contact_radius_m", contact_radius_m, "must be > 0");
  Require(press_period_s > 0, "press_period_s", press_period_s, "must be > 0");
  Require(path_radius_m >= 0, "path_radius_m", path_radius_m, "must be >= 0");
  Require(path_period_s > 0, "path_period_s", path_period_s, "must be > 0");
}

TactileSimModel::TactileSimModel(const TactileSimParams& p)
    : p_(p), random_(static_cast<std::uint64_t>(p.seed)) {}

void TactileSimModel::Render(double t_s, TactileFrame& frame, ContactTruth& truth) {
  // Force profile over one press cycle: ramp up, hold, ramp down, rest (quarters).
  const double phase = std::fmod(t_s, p_.press_period_s) / p_.press_period_s;
  double level = 0;
  if (phase < 0.25) {
    level = phase / 0.25;
  } else if (phase < 0.5) {
    level = 1;
  } else if (phase < 0.75) {
    level = (0.75 - phase) / 0.25;
  }
  const double force_n = level * p_.peak_force_n;
  const double angle = 2 * M_PI * t_s / p_.path_period_s;
  const double centre_x = 0.5 * (p_.cols - 1) * p_.pitch_m + p_.path_radius_m * std::cos(angle);
  const double centre_y = 0.5 * (p_.rows - 1) * p_.pitch_m + p_.path_radius_m * std::sin(angle);
  const double a = force_n > 0 ? p_.contact_radius_m * std::cbrt(force_n / p_.peak_force_n) : 0;
  const double p0 = a > 0 ? 3 * force_n / (2 * M_PI * a * a) : 0;
  const double taxel_area = p_.pitch_m * p_.pitch_m;

  frame.rows = p_.rows;
  frame.cols = p_.cols;
  frame.pitch_m = p_.pitch_m;
  for (int r = 0; r < p_.rows; ++r) {
    for (int c = 0; c < p_.cols; ++c) {
      const double dx = c * p_.pitch_m - centre_x;
      const double dy = r * p_.pitch_m - centre_y;
      const double rho2 = (dx * dx + dy * dy) / (a * a + 1e-30);
      const double pressure = rho2 < 1 ? p0 * std::sqrt(1 - rho2) : 0;
      const double counts = p_.baseline_counts + p_.counts_per_n * pressure * taxel_area +
                            p_.noise_counts * random_.Gaussian();
      frame.at(r, c) = static_cast<float>(std::clamp(std::round(counts), 0.0, 4095.0));
    }
  }
  truth.count = force_n > 0 ? 1 : 0;
  truth.contacts[0] = {centre_x, centre_y, force_n, 0.0, M_PI * a * a, false};
}

TactileSim::TactileSim(const Params& p)
    : model_(p), period_ns_(static_cast<std::int64_t>(std::llround(1e9 / p.rate_hz))) {}

void TactileSim::Process() {
  const std::int64_t now = NowNs();
  if (start_ns_ < 0) start_ns_ = now;
  model_.Render(static_cast<double>(now - start_ns_) * 1e-9, frame_, truth_);
  frames.Emit(frame_, now);
  truth.Emit(truth_, now);
}

}  // namespace vtp
