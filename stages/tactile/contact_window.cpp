#include "stages/tactile/contact_window.h"

#include <algorithm>

#include "pipeline/check.h"

namespace vtp {

ContactFrameWindow::ContactFrameWindow(int frames, int max_taxels)
    : frames_(frames),
      max_taxels_(max_taxels),
      history_(static_cast<std::size_t>(frames) * static_cast<std::size_t>(max_taxels)),
      sum_(static_cast<std::size_t>(max_taxels)),
      average_(static_cast<std::size_t>(max_taxels)) {
  VTP_CHECK(frames >= 1 && max_taxels >= 1);
}

void ContactFrameWindow::Reset() {
  filled_ = 0;
  next_ = 0;
  std::fill(sum_.begin(), sum_.end(), 0.0);
}

std::span<const float> ContactFrameWindow::Push(std::span<const float> values) {
  const int n = static_cast<int>(values.size());
  VTP_CHECK(n >= 1 && n <= max_taxels_);
  if (n != size_) {
    size_ = n;
    Reset();
  }
  float* slot = history_.data() + static_cast<std::ptrdiff_t>(next_) * max_taxels_;
  const bool evict = filled_ == frames_;
  if (!evict) ++filled_;
  const double inv = 1.0 / filled_;
  for (int i = 0; i < n; ++i) {
    double& s = sum_[static_cast<std::size_t>(i)];
    if (evict) s -= slot[i];
    s += values[static_cast<std::size_t>(i)];
    slot[i] = values[static_cast<std::size_t>(i)];
    average_[static_cast<std::size_t>(i)] = static_cast<float>(s * inv);
  }
  next_ = next_ + 1 == frames_ ? 0 : next_ + 1;
  return {average_.data(), static_cast<std::size_t>(n)};
}

}  // namespace vtp
