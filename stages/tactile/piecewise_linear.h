#pragma once
/// @file
/// Piecewise-linear response curves: the per-taxel calibration form of Bielefeld's
/// tactile_filters (a YAML map `raw: value`), reproduced to the float.
///
/// Breakpoints are strictly increasing in x; between two the value is linear, outside the
/// first and last it is clamped to the end values. The arithmetic is the one tactile_filters
/// does, in float, so its published expectations hold with EXPECT_FLOAT_EQ.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace vtp {

/// Maps `x` through the curve with breakpoints (`xs[k]`, `ys[k]`). `xs` is strictly
/// increasing and holds at least two points (not checked here: this is the hot path, and
/// inline for it). At a breakpoint the value is that breakpoint's; NaN maps to the first.
inline float MapPiecewiseLinear(std::span<const float> xs, std::span<const float> ys, float x) {
  // `next` is the first breakpoint strictly greater than x, as tactile_filters finds it
  // (std::map::upper_bound), so a value on a breakpoint returns that breakpoint's value
  // exactly. Curves are short: count without branches, or halve without branches.
  std::size_t next = 0;
  if (xs.size() <= 8) {
    for (const float b : xs) next += b <= x;
  } else {
    const float* base = xs.data();
    std::size_t len = xs.size();
    while (len > 1) {
      const std::size_t half = len / 2;
      base = base[half - 1] <= x ? base + half : base;
      len -= half;
    }
    next = static_cast<std::size_t>(base - xs.data()) + (*base <= x);
  }
  if (next == 0) return ys.front();  // below the first breakpoint, or NaN
  if (next == xs.size()) return ys.back();
  const std::size_t prev = next - 1;
  return ys[prev] + (x - xs[prev]) / (xs[next] - xs[prev]) * (ys[next] - ys[prev]);
}

/// Why `xs`/`ys` cannot be a curve ("" when they can): fewer than two points, sizes that
/// differ, a non-finite coordinate, or x not strictly increasing (naming the index).
std::string PiecewiseLinearProblem(std::span<const float> xs, std::span<const float> ys);

/// A validated curve that owns its breakpoints.
class PiecewiseLinear {
 public:
  /// Throws std::invalid_argument with PiecewiseLinearProblem's text when invalid.
  PiecewiseLinear(std::vector<float> xs, std::vector<float> ys);

  float Map(float x) const { return MapPiecewiseLinear(xs_, ys_, x); }
  const std::vector<float>& xs() const { return xs_; }
  const std::vector<float>& ys() const { return ys_; }
  int size() const { return static_cast<int>(xs_.size()); }

  /// [first x, last x]: where the curve is not clamped.
  float input_min() const { return xs_.front(); }
  float input_max() const { return xs_.back(); }
  /// Smallest and largest value the curve takes.
  float output_min() const;
  float output_max() const;

  bool operator==(const PiecewiseLinear&) const = default;

 private:
  std::vector<float> xs_;
  std::vector<float> ys_;
};

}  // namespace vtp
