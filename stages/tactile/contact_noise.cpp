#include "stages/tactile/contact_noise.h"

#include <algorithm>
#include <cmath>

#include "pipeline/check.h"

namespace vtp {

ContactNoiseEstimator::ContactNoiseEstimator(int frames, int max_taxels)
    : frames_(frames), scratch_(static_cast<std::size_t>(max_taxels)) {
  VTP_CHECK(frames >= 0 && max_taxels >= 1);
}

bool ContactNoiseEstimator::Offer(std::span<const float> values, double floor_pa) {
  if (done() || values.empty()) return false;
  VTP_CHECK(values.size() <= scratch_.size());
  float peak = values[0];
  for (std::size_t i = 0; i < values.size(); ++i) {
    scratch_[i] = std::fabs(values[i]);
    peak = std::max(peak, values[i]);
  }
  const auto middle = scratch_.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(scratch_.begin(), middle,
                   scratch_.begin() + static_cast<std::ptrdiff_t>(values.size()));
  // 1.4826 · MAD estimates σ of a Gaussian (the median of |p| about zero).
  const double robust_std = 1.4826 * static_cast<double>(*middle);
  if (!(peak <= std::max(floor_pa, kRejectK * robust_std))) return false;
  double sum = 0;
  for (const float v : values) sum += static_cast<double>(v) * v;
  sum_squares_ += sum;
  values_ += static_cast<double>(values.size());
  ++accepted_;
  return true;
}

double ContactNoiseEstimator::std_pa() const {
  return values_ > 0 ? std::sqrt(sum_squares_ / values_) : 0.0;
}

void ContactNoiseEstimator::Reset() {
  accepted_ = 0;
  sum_squares_ = 0;
  values_ = 0;
}

}  // namespace vtp
