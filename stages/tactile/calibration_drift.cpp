#include "stages/tactile/calibration_drift.h"

#include <algorithm>
#include <cmath>

#include "pipeline/check.h"

namespace vtp {
namespace {

/// The free taxels' α–β step, branch-free so that it vectorizes; held and skipped
/// taxels keep their state here.
void FollowFree(std::size_t n, const float* __restrict raw, const std::uint8_t* __restrict hold,
                const std::uint8_t* __restrict skip, double dt_s, double k_level, double k_rate,
                double* __restrict level, double* __restrict rate, float* __restrict baseline_f) {
  const double k_rate_per_s = k_rate / dt_s;
  for (std::size_t i = 0; i < n; ++i) {
    const double b = level[i] + rate[i] * dt_s;
    const double e = static_cast<double>(raw[i]) - b;
    const bool free = (hold[i] | skip[i]) == 0;
    const double l = free ? b + k_level * e : level[i];
    rate[i] = free ? rate[i] + k_rate_per_s * e : rate[i];
    level[i] = l;
    baseline_f[i] = static_cast<float>(l);
  }
}

}  // namespace

BaselineDrift::BaselineDrift(int taxels) {
  VTP_CHECK(taxels >= 1);
  const auto n = static_cast<std::size_t>(taxels);
  level_.assign(n, 0);
  rate_.assign(n, 0);
  baseline_f_.assign(n, 0);
  holding_.assign(n, 0);
  holds_.assign(n, Hold{});
}

void BaselineDrift::Reset(std::span<const double> baseline_counts) {
  VTP_CHECK(baseline_counts.size() == level_.size());
  std::copy(baseline_counts.begin(), baseline_counts.end(), level_.begin());
  std::copy(baseline_counts.begin(), baseline_counts.end(), baseline_f_.begin());
  std::fill(rate_.begin(), rate_.end(), 0.0);
  std::fill(holding_.begin(), holding_.end(), std::uint8_t{0});
}

void BaselineDrift::Update(std::span<const float> raw, std::span<const std::uint8_t> hold,
                           std::span<const std::uint8_t> skip, std::span<const float> sign,
                           std::span<const float> threshold, double dt_s, double tau_s) {
  const std::size_t n = level_.size();
  VTP_CHECK(raw.size() == n && hold.size() == n && skip.size() == n && sign.size() == n &&
            threshold.size() == n);
  if (!(dt_s > 0) || !(tau_s > 0)) return;
  if (dt_s != last_dt_s_ || tau_s != last_tau_s_) {
    last_dt_s_ = dt_s;
    last_tau_s_ = tau_s;
    const double a = -std::expm1(-dt_s / tau_s);
    k_level_ = a * (2 - a);
    k_rate_ = a * a;
  }
  // Holds that end keep their correction, and the rate it found.
  for (std::size_t i = 0; i < n; ++i) {
    if (!holding_[i] || hold[i] || skip[i]) continue;
    level_[i] += holds_[i].correction;
    rate_[i] += holds_[i].correction_rate;
    holding_[i] = 0;
  }
  FollowFree(n, raw.data(), hold.data(), skip.data(), dt_s, k_level_, k_rate_, level_.data(),
             rate_.data(), baseline_f_.data());
  for (std::size_t i = 0; i < n; ++i) {
    if (hold[i] && !skip[i]) Held(i, raw[i], sign[i], threshold[i], dt_s, tau_s);
  }
}

void BaselineDrift::Held(std::size_t i, float raw, float sign, float threshold, double dt_s,
                         double tau_s) {
  Hold& h = holds_[i];
  if (!holding_[i]) {
    holding_[i] = 1;
    h = Hold{};
  }
  level_[i] += rate_[i] * dt_s;
  h.t_s += dt_s;
  const double x = h.t_s;
  const double d = static_cast<double>(raw) - level_[i];
  h.n += 1;
  h.x += x;
  h.xx += x * x;
  h.d += d;
  h.xd += x * d;
  h.correction = 0;
  h.correction_rate = 0;
  const double sxx = h.xx - h.x * h.x / h.n;
  if (h.n >= 3 && sxx > 0) {
    const double rho = (h.xd - h.x * h.d / h.n) / sxx;
    const double intercept = (h.d - rho * h.x) / h.n;  // L, the faint load
    const double faint = std::clamp(2 - sign * intercept / std::max(threshold, 1e-6f), 0.0, 1.0);
    const double slow = x * x / (x * x + tau_s * tau_s);
    h.correction_rate = faint * slow * rho;
    h.correction = h.correction_rate * x;
  }
  baseline_f_[i] = static_cast<float>(level_[i] + h.correction);
}

}  // namespace vtp
