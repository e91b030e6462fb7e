#include "apps/plot/ticks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vtp::plot {

void RangeBuilder::Include(double v) {
  if (!std::isfinite(v)) return;
  if (empty()) {
    lo = hi = v;
  } else {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
}

Range Normalised(const RangeBuilder& r, double pad) {
  if (r.empty()) return {0, 1};
  Range out{r.lo, r.hi};
  if (out.span() <= 1e-12 * std::max(1.0, std::abs(out.lo))) {
    const double half = std::abs(out.lo) > 10 ? 0.1 * std::abs(out.lo) : 1.0;
    out = {out.lo - half, out.hi + half};
  }
  const double p = pad * out.span();
  return {out.lo - p, out.hi + p};
}

Ticks NiceTicks(const Range& r, int target, bool keep_range) {
  Ticks t;
  const double span = r.span() > 0 ? r.span() : 1.0;
  const double raw = span / std::max(1, target);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / magnitude;
  const double nice = fraction < 1.5 ? 1 : fraction < 3 ? 2 : fraction < 7 ? 5 : 10;
  t.step = nice * magnitude;
  t.range = keep_range ? r
                       : Range{std::floor(r.lo / t.step + 1e-9) * t.step,
                               std::ceil(r.hi / t.step - 1e-9) * t.step};
  if (t.range.span() <= 0) t.range.hi = t.range.lo + t.step;
  const double first = std::ceil(t.range.lo / t.step - 1e-9) * t.step;
  for (double v = first; v <= t.range.hi + 1e-9 * t.step; v += t.step) {
    t.values.push_back(std::abs(v) < 1e-12 * t.step ? 0.0 : v);
    if (t.values.size() > 100) break;  // a degenerate step: never loop forever
  }
  t.decimals = std::max(0, static_cast<int>(-std::floor(std::log10(t.step) + 1e-9)));
  return t;
}

std::string FormatTick(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  std::string s = text;
  if (s.find_first_not_of("-0.") == std::string::npos && s.front() == '-') s.erase(0, 1);
  return s;
}

}  // namespace vtp::plot
