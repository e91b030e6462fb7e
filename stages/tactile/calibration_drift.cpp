#include "stages/tactile/calibration_drift.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "pipeline/check.h"

namespace vtp {
namespace {

constexpr std::size_t kChunks = 8;

void Accumulate(std::size_t n, const float* __restrict raw, const std::uint8_t* __restrict hold,
                const std::uint8_t* __restrict core, const std::uint8_t* __restrict skip,
                float* __restrict sum, std::uint8_t* __restrict hold_any,
                std::uint8_t* __restrict core_any, std::uint8_t* __restrict skip_any) {
  // A skipped reading (NaN) may enter the sum: its chunk's step skips the taxel and
  // clears the sum.
  for (std::size_t i = 0; i < n; ++i) sum[i] += raw[i];
  for (std::size_t i = 0; i < n; ++i) {
    hold_any[i] |= hold[i];
    core_any[i] |= core[i];
    skip_any[i] |= skip[i];
  }
}

struct Gains {
  double dt_s, k_level, k_rate_per_s, now_s;
};

/// Every taxel's step, branch-free: holds that end keep their correction and its rate;
/// free taxels follow (α–β); held ones are extrapolated; skipped ones keep everything.
/// The baseline is level + correction rate × time held.
void Step(std::size_t n, const float* __restrict raw, const std::uint8_t* __restrict hold,
          const std::uint8_t* __restrict skip, const Gains& g, double* __restrict level,
          double* __restrict rate, double* __restrict hold_start_s,
          double* __restrict correction_rate, std::uint8_t* __restrict holding,
          float* __restrict baseline_f) {
  for (std::size_t i = 0; i < n; ++i) {
    const bool h = hold[i] != 0, s = skip[i] != 0, was = holding[i] != 0;
    const double held_s = g.now_s - hold_start_s[i];
    const bool ends = was & !h & !s;
    const double cr = correction_rate[i];
    const double l = level[i] + (ends ? cr * held_s : 0.0);
    const double r = rate[i] + (ends ? cr : 0.0);
    const double b = l + r * g.dt_s;
    const double e = static_cast<double>(raw[i]) - b;
    const bool free = !(h | s);
    const double new_level = free ? b + g.k_level * e : (s ? l : b);
    level[i] = new_level;
    rate[i] = free ? r + g.k_rate_per_s * e : r;
    const bool starts = h & !s & !was;
    const double start = starts ? g.now_s : hold_start_s[i];
    hold_start_s[i] = start;
    const double new_cr = (ends | starts) ? 0.0 : cr;
    correction_rate[i] = new_cr;
    holding[i] = s ? was : h;
    baseline_f[i] = static_cast<float>(new_level + new_cr * (g.now_s - start));
  }
}

}  // namespace

BaselineDrift::BaselineDrift(int taxels) {
  VTP_CHECK(taxels >= 1);
  const auto n = static_cast<std::size_t>(taxels);
  level_.assign(n, 0);
  rate_.assign(n, 0);
  hold_start_s_.assign(n, 0);
  correction_rate_.assign(n, 0);
  baseline_f_.assign(n, 0);
  holding_.assign(n, 0);
  fits_.assign(n, Fit{});
  sum_counts_.assign(n, 0);
  mean_counts_.assign(n, 0);
  hold_any_.assign(n, 0);
  core_any_.assign(n, 0);
  skip_any_.assign(n, 0);
  chunk_dt_s_.assign(kChunks, 0);
  chunk_frames_.assign(kChunks, 0);
}

void BaselineDrift::Reset(std::span<const double> baseline_counts) {
  VTP_CHECK(baseline_counts.size() == level_.size());
  std::copy(baseline_counts.begin(), baseline_counts.end(), level_.begin());
  std::copy(baseline_counts.begin(), baseline_counts.end(), baseline_f_.begin());
  std::fill(rate_.begin(), rate_.end(), 0.0);
  std::fill(hold_start_s_.begin(), hold_start_s_.end(), 0.0);
  std::fill(correction_rate_.begin(), correction_rate_.end(), 0.0);
  std::fill(holding_.begin(), holding_.end(), std::uint8_t{0});
  std::fill(fits_.begin(), fits_.end(), Fit{});
  std::fill(sum_counts_.begin(), sum_counts_.end(), 0.0f);
  std::fill(hold_any_.begin(), hold_any_.end(), std::uint8_t{0});
  std::fill(core_any_.begin(), core_any_.end(), std::uint8_t{0});
  std::fill(skip_any_.begin(), skip_any_.end(), std::uint8_t{0});
  std::fill(chunk_dt_s_.begin(), chunk_dt_s_.end(), 0.0);
  std::fill(chunk_frames_.begin(), chunk_frames_.end(), 0);
  now_s_ = 0;
  frame_ = 0;
}

void BaselineDrift::Update(std::span<const float> raw, std::span<const std::uint8_t> hold,
                           std::span<const std::uint8_t> core, std::span<const std::uint8_t> skip,
                           std::span<const float> sign, std::span<const float> threshold,
                           double dt_s, double tau_s) {
  const std::size_t n = level_.size();
  VTP_CHECK(raw.size() == n && hold.size() == n && core.size() == n && skip.size() == n &&
            sign.size() == n && threshold.size() == n);
  if (!(dt_s > 0) || !(tau_s > 0)) return;
  // Drift is slow: each frame only accumulates (counts, and whether the taxel was held,
  // in contact or skipped); the tracker steps one contiguous chunk of the taxels per
  // frame on the mean of that chunk's last kChunks frames, so every taxel steps every
  // kChunks frames (4 ms at 1.9 kHz) at a constant cost per frame.
  Accumulate(n, raw.data(), hold.data(), core.data(), skip.data(), sum_counts_.data(),
             hold_any_.data(), core_any_.data(), skip_any_.data());
  now_s_ += dt_s;
  for (auto& c : chunk_dt_s_) c += dt_s;
  for (auto& c : chunk_frames_) ++c;
  const std::size_t chunk = frame_++ % kChunks;
  const std::size_t lo = n * chunk / kChunks, hi = n * (chunk + 1) / kChunks;
  const double step_s = chunk_dt_s_[chunk];
  const float frames = static_cast<float>(chunk_frames_[chunk]);
  chunk_dt_s_[chunk] = 0;
  chunk_frames_[chunk] = 0;
  if (hi == lo) return;
  for (std::size_t i = lo; i < hi; ++i) {
    mean_counts_[i] = sum_counts_[i] / frames;
    sum_counts_[i] = 0;
  }
  if (step_s != gain_step_s_ || tau_s != gain_tau_s_) {  // constant at a steady frame rate
    gain_step_s_ = step_s;
    gain_tau_s_ = tau_s;
    gain_alpha_ = -std::expm1(-step_s / tau_s);
  }
  const double a = gain_alpha_;
  const Gains g{step_s, a * (2 - a), a * a / step_s, now_s_};
  const std::size_t m = hi - lo;
  Step(m, mean_counts_.data() + lo, hold_any_.data() + lo, skip_any_.data() + lo, g,
       level_.data() + lo, rate_.data() + lo, hold_start_s_.data() + lo,
       correction_rate_.data() + lo, holding_.data() + lo, baseline_f_.data() + lo);
  // The chunk's masks are cleared as they are read (not by std::fill: four small memset
  // calls a frame).
  for (std::size_t i = lo; i < hi; ++i) {
    const bool rim = hold_any_[i] && !core_any_[i] && !skip_any_[i];
    hold_any_[i] = core_any_[i] = skip_any_[i] = 0;
    if (rim) FitRim(i, mean_counts_[i], frames, sign[i], threshold[i], tau_s);
  }
}

void BaselineDrift::FitRim(std::size_t i, float counts, float frames, float sign, float threshold,
                           double tau_s) {
  Fit& f = fits_[i];
  const double start = hold_start_s_[i];
  if (f.hold_start_s != start) f = Fit{start};
  const double x = now_s_ - start;
  const double d = static_cast<double>(counts) - level_[i];
  const double w = frames;  // the mean of this many frames
  f.n += w;
  f.x += w * x;
  f.xx += w * x * x;
  f.d += w * d;
  f.xd += w * x * d;
  double correction_rate = 0;
  const double sxx = f.xx - f.x * f.x / f.n;
  if (f.n >= 3 && sxx > 0) {
    const double rho = (f.xd - f.x * f.d / f.n) / sxx;
    const double intercept = (f.d - rho * f.x) / f.n;  // L, the faint load
    const double faint = std::clamp(2 - sign * intercept / std::max(threshold, 1e-6f), 0.0, 1.0);
    const double slow = x * x / (x * x + tau_s * tau_s);
    correction_rate = faint * slow * rho;
  }
  correction_rate_[i] = correction_rate;
  baseline_f_[i] = static_cast<float>(level_[i] + correction_rate * x);
}

}  // namespace vtp
