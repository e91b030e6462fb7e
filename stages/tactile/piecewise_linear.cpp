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

PiecewiseLinearIndex::PiecewiseLinearIndex(std::span<const float> xs) {
  if (xs.size() < 2) return;  // not a curve: Map is never called on it
  x0_ = xs.front();
  const double range = static_cast<double>(xs.back()) - xs.front();
  // Cells of the narrowest gap's width, as a power of two from 2 per breakpoint up.
  double narrowest = range;
  for (std::size_t k = 1; k < xs.size(); ++k) {
    narrowest = std::min(narrowest, static_cast<double>(xs[k]) - xs[k - 1]);
  }
  std::size_t cells = 1;
  while (cells < 2 * xs.size() && cells < kMaxCells) cells *= 2;
  while (cells < kMaxCells && range / static_cast<double>(cells) > narrowest) cells *= 2;
  scale_ = static_cast<float>(static_cast<double>(cells) / range);
  if (!std::isfinite(scale_)) cells = 1, scale_ = 0;  // a curve too narrow for float cells
  last_cell_ = static_cast<float>(cells - 1);
  // before_[c]: breakpoints whose cell (by the same CellOf Map uses) is below c. CellOf is
  // monotone, so for x in cell c they are all < x and every later one past c is > x.
  // Counted a cell, then summed in place.
  before_.assign(cells, 0);
  for (const float b : xs) ++before_[CellOf(b)];
  std::uint32_t running = 0;
  for (std::uint32_t& c : before_) {
    const std::uint32_t count = c;
    c = running;
    running += count;
    max_per_cell_ = std::max(max_per_cell_, static_cast<int>(count));
  }
}

float PiecewiseLinear::output_min() const { return *std::min_element(ys_.begin(), ys_.end()); }
float PiecewiseLinear::output_max() const { return *std::max_element(ys_.begin(), ys_.end()); }

}  // namespace vtp
