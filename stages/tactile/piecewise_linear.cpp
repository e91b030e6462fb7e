#include "stages/tactile/piecewise_linear.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vtp {

std::string PiecewiseLinearProblem(std::span<const float> xs, std::span<const float> ys) {
  if (xs.size() != ys.size()) return "breakpoint inputs and values differ in number";
  if (xs.size() < 2) {
    return "a piecewise-linear map needs at least 2 breakpoints, got " + std::to_string(xs.size());
  }
  for (std::size_t k = 0; k < xs.size(); ++k) {
    if (!std::isfinite(xs[k]) || !std::isfinite(ys[k])) {
      return "breakpoint " + std::to_string(k) + " is not finite";
    }
    if (k > 0 && !(xs[k] > xs[k - 1])) {
      return "breakpoints must be strictly increasing, but breakpoint " + std::to_string(k) + " (" +
             std::to_string(xs[k]) + ") does not exceed the one before (" +
             std::to_string(xs[k - 1]) + ")";
    }
  }
  return "";
}

PiecewiseLinear::PiecewiseLinear(std::vector<float> xs, std::vector<float> ys)
    : xs_(std::move(xs)), ys_(std::move(ys)) {
  const std::string problem = PiecewiseLinearProblem(xs_, ys_);
  if (!problem.empty()) throw std::invalid_argument(problem);
}

float PiecewiseLinear::output_min() const { return *std::min_element(ys_.begin(), ys_.end()); }
float PiecewiseLinear::output_max() const { return *std::max_element(ys_.begin(), ys_.end()); }

}  // namespace vtp
