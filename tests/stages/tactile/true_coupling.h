#pragma once
/// @file
/// The simulator's crosstalk at a kernel offset, for the kernel fit tests.

#include <cmath>

namespace vtp::testing {

/// The simulator's coupling at offset (drow, dcol) with far coupling `far` and a scan ghost
/// `ghost`, decay `decay` (tactile_mismatch.h's forms); taps beyond the kernel's reach
/// (the ghost's 4th column back) are added to the nearest tap on its line, which is what a
/// kernel of radius 3 can take of them.
inline double TrueCoupling(int drow, int dcol, double ratio, double far, double ghost,
                           double decay) {
  const double d = std::hypot(drow, dcol);
  double c = 0;
  if (d == 1) c += ratio;
  if (d >= std::sqrt(2.0) - 1e-9 && d <= 3 + 1e-9) c += far * std::pow(std::sqrt(2.0) / d, 3);
  if (drow == 0 && dcol < 0 && dcol >= -3) {
    c += ghost * std::pow(decay, -dcol - 1);
    if (dcol == -3) c += ghost * std::pow(decay, 3);  // the 4th column back
  }
  return c;
}

}  // namespace vtp::testing
