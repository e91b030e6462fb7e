#include "stages/tactile/calibration_core.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "pipeline/check.h"

namespace vtp {
namespace {
std::size_t At(int i) { return static_cast<std::size_t>(i); }

// The per-taxel passes are written over restrict pointers in plain float so that they
// vectorize.

/// At the ADC limit in the loaded direction, or not finite: outside the open interval
/// (low, high), which is (−∞, rail) for a positive gain and (rail, ∞) for a negative one.
/// The same test as sign·(raw − rail) < 0 and raw finite (a float difference is negative
/// exactly when raw < rail), in two compares; NaN fails both.
inline bool Bad(float raw, float low, float high) { return !((low < raw) & (raw < high)); }

/// Counts above baseline, contact and pressure; returns the taxels in contact and sets
/// `bad` to the number at the ADC limit or non-finite (NaN fails the comparison).
int Measure(std::size_t n, const float* __restrict raw, const float* __restrict baseline,
            const float* __restrict sign, const float* __restrict threshold,
            const float* __restrict gain, const float* __restrict low, const float* __restrict high,
            std::uint8_t* __restrict contact, float* __restrict p, int& bad) {
  int in_contact = 0;
  int outside = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float d = raw[i] - baseline[i];
    const bool touching = sign[i] * d > threshold[i];
    contact[i] = touching;
    in_contact += touching;
    p[i] = gain[i] * d;
    outside += Bad(raw[i], low[i], high[i]);
  }
  bad = outside;
  return in_contact;
}

}  // namespace

TaxelCalibrator::TaxelCalibrator(const CalibrationData& data, const TaxelCalibratorOptions& options)
    : options_(options),
      rows_(data.rows),
      cols_(data.cols),
      n_(data.rows * data.cols),
      drift_(std::max(n_, 1)) {
  if (rows_ < 1 || cols_ < 1) throw std::invalid_argument("calibration has no taxels");
  const auto n = At(n_);
  if (data.gain_pa_per_count.size() != n || data.offset_counts.size() != n) {
    throw std::invalid_argument("calibration needs rows·cols gains and offsets");
  }
  if (!data.pwl.empty() && data.pwl.size() != 1 && data.pwl.size() != n) {
    throw std::invalid_argument("calibration needs 0, 1 or rows·cols curves");
  }
  gain_.resize(n);
  sign_.resize(n);
  valid_low_.resize(n);
  valid_high_.resize(n);
  offset_ = data.offset_counts;
  for (std::size_t i = 0; i < n; ++i) {
    gain_[i] = static_cast<float>(data.gain_pa_per_count[i]);
    sign_[i] = gain_[i] < 0 ? -1.0f : 1.0f;
    constexpr float kInf = std::numeric_limits<float>::infinity();
    const auto rail =
        static_cast<float>(gain_[i] < 0 ? options_.adc_min_counts : options_.adc_max_counts);
    valid_low_[i] = gain_[i] < 0 ? rail : -kInf;
    valid_high_[i] = gain_[i] < 0 ? kInf : rail;
  }

  // Curves in one pool; a shared curve is stored once.
  pwl_begin_.assign(n, 0);
  pwl_size_.assign(n, 0);
  const auto add_curve = [&](const PiecewiseLinear& curve) {
    const int begin = static_cast<int>(pwl_x_.size());
    pwl_x_.insert(pwl_x_.end(), curve.xs().begin(), curve.xs().end());
    pwl_y_.insert(pwl_y_.end(), curve.ys().begin(), curve.ys().end());
    return begin;
  };
  if (data.pwl.size() == 1 && data.pwl[0]) {
    const int begin = add_curve(*data.pwl[0]);
    std::fill(pwl_begin_.begin(), pwl_begin_.end(), begin);
    std::fill(pwl_size_.begin(), pwl_size_.end(), data.pwl[0]->size());
  } else if (data.pwl.size() == n) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!data.pwl[i]) continue;
      pwl_begin_[i] = add_curve(*data.pwl[i]);
      pwl_size_[i] = data.pwl[i]->size();
    }
  }
  any_pwl_ = !pwl_x_.empty();
  shared_pwl_ = data.pwl.size() == 1 && data.pwl[0];
  if (shared_pwl_) pwl_index_ = PiecewiseLinearIndex(pwl_x_);

  for (int i : data.dead) {
    if (i < 0 || i >= n_) throw std::invalid_argument("dead taxel index out of range");
  }
  file_dead_ = data.dead;
  std::sort(file_dead_.begin(), file_dead_.end());
  file_dead_.erase(std::unique(file_dead_.begin(), file_dead_.end()), file_dead_.end());

  tare_first_.assign(n, 0);
  tare_sum_.assign(n, 0);
  tare_sum_sq_.assign(n, 0);
  baseline_.assign(n, 0);
  noise_.assign(n, 0);
  threshold_.assign(n, 0);
  dead_.reserve(n);
  invalid_.assign(n, 0);
  bad_.reserve(n);
  contact_.assign(n, 0);
  row_dilated_.assign(n, 0);
  frozen_.assign(n, 0);
  work_.assign(n, 0);
  if (data.has_crosstalk()) crosstalk_.emplace(data.Coupling());
  ResetTare();
}

void TaxelCalibrator::ResetTare() {
  std::fill(invalid_.begin(), invalid_.end(), std::uint8_t{0});
  dead_.clear();
  for (int i : file_dead_) MarkDead(i);
  tare_count_ = 0;
  std::fill(tare_sum_.begin(), tare_sum_.end(), 0.0);
  std::fill(tare_sum_sq_.begin(), tare_sum_sq_.end(), 0.0);
  tare_done_ = false;
  if (options_.tare_frames == 0) {
    baseline_ = offset_;
    drift_.Reset(baseline_);
    std::fill(noise_.begin(), noise_.end(), static_cast<float>(options_.noise_floor_counts));
    std::fill(threshold_.begin(), threshold_.end(),
              static_cast<float>(options_.contact_threshold_sigma * options_.noise_floor_counts));
    tare_done_ = true;
  }
  report_ = CalibrationReport{};
  report_.dead = static_cast<int>(dead_.size());
}

void TaxelCalibrator::MarkDead(int i) {
  if (invalid_[At(i)]) return;
  invalid_[At(i)] = 1;
  dead_.insert(std::upper_bound(dead_.begin(), dead_.end(), i), i);  // capacity reserved
}

void TaxelCalibrator::Tare(std::span<const float> raw) {
  const auto n = At(n_);
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(raw[i])) {
      ++report_.non_finite;
    }
  }
  if (report_.non_finite > 0) return;  // a frame with NaN does not enter the tare
  if (tare_count_ == 0) std::copy(raw.begin(), raw.end(), tare_first_.begin());
  for (std::size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(raw[i]) - tare_first_[i];
    tare_sum_[i] += x;
    tare_sum_sq_[i] += x * x;
  }
  if (++tare_count_ == options_.tare_frames) FinishTare();
}

void TaxelCalibrator::FinishTare() {
  const auto n = At(n_);
  const double count = tare_count_;
  int stuck = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double mean = tare_sum_[i] / count;
    const double var =
        count > 1 ? std::max(0.0, (tare_sum_sq_[i] - tare_sum_[i] * mean) / (count - 1)) : 0.0;
    baseline_[i] = tare_first_[i] + mean;
    noise_[i] = static_cast<float>(std::max(std::sqrt(var), options_.noise_floor_counts));
    threshold_[i] = static_cast<float>(options_.contact_threshold_sigma * noise_[i]);
    if (tare_sum_sq_[i] == 0) ++stuck;
  }
  // Zero variance on most taxels means a noiseless source (a simulator), not dead ones.
  if (options_.detect_stuck && tare_count_ > 1 && 2 * stuck <= n_) {
    for (int i = 0; i < n_; ++i) {
      if (tare_sum_sq_[At(i)] == 0) MarkDead(i);
    }
  }
  drift_.Reset(baseline_);
  tare_done_ = true;
  report_.dead = static_cast<int>(dead_.size());
}

void TaxelCalibrator::Dilate() {
  // 3 × 3 dilation of contact_ into frozen_, separably: along rows, then along columns,
  // each as one pass over the whole array (it vectorizes for any width) with the
  // wrapped-around ends fixed afterwards.
  const auto n = At(n_);
  const auto cols = At(cols_);
  const std::uint8_t* __restrict c = contact_.data();
  std::uint8_t* __restrict d = row_dilated_.data();
  if (cols == 1) {
    std::copy(c, c + n, d);
  } else {
    d[0] = c[0] | c[1];
    for (std::size_t i = 1; i + 1 < n; ++i) d[i] = c[i - 1] | c[i] | c[i + 1];
    d[n - 1] = c[n - 2] | c[n - 1];
    for (std::size_t r = 0; r < At(rows_); ++r) {  // a row's ends see only their row
      d[r * cols] = c[r * cols] | c[r * cols + 1];
      d[r * cols + cols - 1] = c[r * cols + cols - 2] | c[r * cols + cols - 1];
    }
  }
  std::uint8_t* __restrict f = frozen_.data();
  if (rows_ == 1) {
    std::copy(d, d + n, f);
    return;
  }
  for (std::size_t k = 0; k < cols; ++k) f[k] = d[k] | d[k + cols];
  // The rows between as one loop with its trip count up front (written as i + cols < n
  // it stayed scalar: 1 byte a cycle, 12 % of a 16 × 16 frame without crosstalk).
  const std::size_t inner = n - 2 * cols;
  const std::uint8_t* __restrict up = d;
  const std::uint8_t* __restrict down = d + 2 * cols;
  std::uint8_t* __restrict out = f + cols;
  for (std::size_t k = 0; k < inner; ++k) out[k] = up[k] | up[k + cols] | down[k];
  for (std::size_t i = n - cols; i < n; ++i) f[i] = d[i - cols] | d[i];
}

float TaxelCalibrator::NeighbourMean(std::span<const float> p, int i) const {
  const int r = i / cols_;
  const int c = i % cols_;
  float sum = 0;
  int count = 0;
  for (int rr = std::max(r - 1, 0); rr <= std::min(r + 1, rows_ - 1); ++rr) {
    for (int cc = std::max(c - 1, 0); cc <= std::min(c + 1, cols_ - 1); ++cc) {
      const int j = rr * cols_ + cc;
      if (j == i || invalid_[At(j)]) continue;
      sum += p[At(j)];
      ++count;
    }
  }
  return count > 0 ? sum / static_cast<float>(count) : 0.0f;
}

float TaxelCalibrator::NeighbourFill(std::span<const float> p, int i) const {
  // The least-squares quadratic through the 8 neighbours, at the taxel: their mean plus
  // the curvature term 3/8·(Σ edge − Σ corner neighbours). It follows the dome of a
  // contact where the mean (exact only on a plane) does not: over dead taxels inside Hertz
  // contacts of radius 1.6 taxels the RMS error falls from 5.4 % of the contact's force to
  // 2.5 %, the worst from 15.6 % to 6.4 % (a dead taxel on the shoulder of
  // tactile_accuracy_test's worst sphere press: 2.7 % to 0.6 %). The curvature term's
  // noise (1.06 σ) is soft-thresholded at 3 of its σ, so on a flat, noisy patch the fill
  // stays the mean (σ/√8). On the array's edge or next to another invalid taxel: the mean.
  const int r = i / cols_;
  const int c = i % cols_;
  if (r < 1 || c < 1 || r + 1 >= rows_ || c + 1 >= cols_) return NeighbourMean(p, i);
  const auto at = [&](int dr, int dc) { return At(i + dr * cols_ + dc); };
  const std::size_t edge[] = {at(-1, 0), at(1, 0), at(0, -1), at(0, 1)};
  const std::size_t corner[] = {at(-1, -1), at(-1, 1), at(1, -1), at(1, 1)};
  float sum_edge = 0, sum_corner = 0;
  for (int k = 0; k < 4; ++k) {
    if (invalid_[edge[k]] | invalid_[corner[k]]) return NeighbourMean(p, i);
    sum_edge += p[edge[k]];
    sum_corner += p[corner[k]];
  }
  const float curvature = 0.375f * (sum_edge - sum_corner);
  const float noise = 3.2f * std::abs(gain_[At(i)]) * noise_[At(i)];
  const float shrunk = std::copysign(std::max(std::abs(curvature) - noise, 0.0f), curvature);
  return (sum_edge + sum_corner) / 8 + shrunk;
}

CalibrationStatus TaxelCalibrator::Calibrate(std::span<const float> raw, double dt_s,
                                             std::span<float> pressure_pa) {
  if (raw.size() != At(n_) || pressure_pa.size() != At(n_)) return CalibrationStatus::kWrongSize;
  report_ = CalibrationReport{};
  report_.dead = static_cast<int>(dead_.size());
  if (!tare_done_) {
    Tare(raw);
    return CalibrationStatus::kTaring;
  }
  const auto n = At(n_);
  float* p = crosstalk_ ? work_.data() : pressure_pa.data();

  // 1. Counts above baseline, contact, gain; then the few bad taxels, if any.
  int bad_count = 0;
  int in_contact =
      Measure(n, raw.data(), drift_.baseline_f().data(), sign_.data(), threshold_.data(),
              gain_.data(), valid_low_.data(), valid_high_.data(), contact_.data(), p, bad_count);
  bad_.clear();
  if (bad_count > 0) {
    for (std::size_t i = 0; i < n; ++i) {
      if (Bad(raw[i], valid_low_[i], valid_high_[i])) {
        bad_.push_back(static_cast<int>(i));  // capacity n: no allocation
      }
    }
  }
  if (shared_pwl_) {
    const std::span<const float> xs(pwl_x_), ys(pwl_y_);
    for (std::size_t i = 0; i < n; ++i) p[i] = pwl_index_.Map(xs, ys, p[i]);
  } else if (any_pwl_) {
    for (std::size_t i = 0; i < n; ++i) {
      const auto size = At(pwl_size_[i]);
      if (size == 0) continue;
      const auto begin = At(pwl_begin_[i]);
      p[i] = MapPiecewiseLinear({pwl_x_.data() + begin, size}, {pwl_y_.data() + begin, size}, p[i]);
    }
  }
  for (int i : dead_) {
    in_contact -= contact_[At(i)];
    contact_[At(i)] = 0;
  }
  for (int i : bad_) invalid_[At(i)] = 1;

  // 2. Fill from valid neighbours; sources are never filled taxels.
  const std::span<const float> measured(p, n);
  for (int i : dead_) p[At(i)] = NeighbourFill(measured, i);
  for (int i : bad_) {
    if (std::binary_search(dead_.begin(), dead_.end(), i)) continue;
    const float mean = NeighbourFill(measured, i);
    if (std::isfinite(raw[At(i)])) {
      ++report_.saturated;
      p[At(i)] = std::max(p[At(i)], mean);
    } else {
      ++report_.non_finite;
      p[At(i)] = mean;
    }
    ++report_.filled;
  }
  report_.filled += static_cast<int>(dead_.size());
  report_.in_contact = in_contact;

  // 3. Crosstalk. The solve needs a value on dead taxels (step 2's, in the coupled field);
  // they are then filled again from their deconvolved neighbours, as without crosstalk, in
  // place: a fill reads no invalid taxel, so never another dead one.
  if (crosstalk_) {
    crosstalk_->Solve(work_, pressure_pa);
    for (int i : dead_) pressure_pa[At(i)] = NeighbourFill(pressure_pa, i);
  }

  // 4. Drift, held around contacts; invalid taxels keep their baseline.
  if (options_.drift_tau_s > 0 && dt_s > 0) {
    if (in_contact > 0) {
      Dilate();
    } else {
      std::fill(frozen_.begin(), frozen_.end(), std::uint8_t{0});
    }
    drift_.Update(raw, frozen_, contact_, invalid_, sign_, threshold_, dt_s, options_.drift_tau_s);
  }
  for (int i : bad_) {
    if (!std::binary_search(dead_.begin(), dead_.end(), i)) invalid_[At(i)] = 0;
  }
  return CalibrationStatus::kCalibrated;
}

}  // namespace vtp
