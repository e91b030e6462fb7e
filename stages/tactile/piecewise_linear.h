#pragma once
/// @file
/// Piecewise-linear response curves: the per-taxel calibration form of Bielefeld's
/// tactile_filters (a YAML map `raw: value`), reproduced to the float.
///
/// Breakpoints are strictly increasing in x; between two the value is linear, outside the
/// first and last it is clamped to the end values. The arithmetic is the one tactile_filters
/// does, in float, so its published expectations hold with EXPECT_FLOAT_EQ.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vtp {

/// The curve's value at `x`, given `next`, the first breakpoint strictly greater than x
/// (0: below the first breakpoint, or NaN; xs.size(): at or past the last): tactile_filters'
/// arithmetic, in float.
inline float InterpolateBefore(std::span<const float> xs, std::span<const float> ys,
                               std::size_t next, float x) {
  if (next == 0) return ys.front();
  if (next == xs.size()) return ys.back();
  const std::size_t prev = next - 1;
  return ys[prev] + (x - xs[prev]) / (xs[next] - xs[prev]) * (ys[next] - ys[prev]);
}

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
  return InterpolateBefore(xs, ys, next, x);
}

/// A constant-time way to MapPiecewiseLinear's breakpoint search, for long curves (the
/// inverse-saturation curve `vtpipe calibrate` writes has 161 points): the range of x split
/// into equal cells, each holding how many breakpoints lie in the cells before it; a value
/// then looks at the breakpoints of its own cell only. Same `next`, so the same value to
/// the bit as MapPiecewiseLinear. The cells (a power of two, at most kMaxCells) are made
/// fine enough for one breakpoint a cell where the curve's spacing allows.
class PiecewiseLinearIndex {
 public:
  static constexpr int kMaxCells = 4096;

  PiecewiseLinearIndex() = default;
  /// For a valid curve's `xs` (see PiecewiseLinearProblem); the index keeps no reference.
  explicit PiecewiseLinearIndex(std::span<const float> xs);

  /// MapPiecewiseLinear(xs, ys, x), with `xs` the breakpoints the index was made for.
  float Map(std::span<const float> xs, std::span<const float> ys, float x) const {
    std::size_t next = 0;
    if (x >= x0_) {  // false for NaN, which maps to the first breakpoint as there
      next = before_[CellOf(x)];
      while (next < xs.size() && xs[next] <= x) ++next;
    }
    return InterpolateBefore(xs, ys, next, x);
  }

  int cells() const { return static_cast<int>(before_.size()); }
  /// The most breakpoints one cell holds (what Map may step over).
  int max_per_cell() const { return max_per_cell_; }

 private:
  /// Cell of `x` ≥ x0: ⌊(x − x0)·scale⌋, clamped to the last; monotone in x.
  std::size_t CellOf(float x) const {
    const float t = (x - x0_) * scale_;
    return t < last_cell_ ? static_cast<std::size_t>(t) : before_.size() - 1;
  }

  float x0_ = 0;
  float scale_ = 0;
  float last_cell_ = 0;                ///< before_.size() − 1, as a float
  std::vector<std::uint32_t> before_;  ///< breakpoints in the cells before each cell
  int max_per_cell_ = 0;
};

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
