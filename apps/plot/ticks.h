#pragma once
/// @file
/// Axis ranges and tick positions for the plots: "nice" steps (1, 2 or 5 × 10^k), the
/// range widened to whole steps, and tick labels with just enough decimals.

#include <string>
#include <vector>

namespace vtp::plot {

/// A closed interval of data values, lo < hi once normalised.
struct Range {
  double lo = 0;
  double hi = 1;
  double span() const { return hi - lo; }
};

/// The smallest range holding every value of `values` (NaNs skipped), or nothing
/// (lo > hi) when there is none; Include() grows it.
struct RangeBuilder {
  double lo = 1;
  double hi = -1;
  void Include(double v);
  bool empty() const { return lo > hi; }
};

/// `r` made usable as an axis: an empty or zero-width range widened around its value
/// (±1, or ±10 % of a large value), then padded by `pad` of its span on each side.
Range Normalised(const RangeBuilder& r, double pad = 0.05);

struct Ticks {
  Range range;                 ///< the axis range (widened to whole steps unless kept)
  double step = 1;             ///< between ticks
  std::vector<double> values;  ///< tick positions inside the range
  int decimals = 0;            ///< for labels: enough to tell neighbours apart
};

/// About `target` ticks over `r`: a nice step, and the range widened to multiples of it
/// (`keep_range` keeps `r` and puts the ticks inside it, for an equal-aspect plot).
Ticks NiceTicks(const Range& r, int target = 6, bool keep_range = false);

/// `value` with `decimals` decimals ("-0" printed as "0").
std::string FormatTick(double value, int decimals);

}  // namespace vtp::plot
