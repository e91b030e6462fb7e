#pragma once
/// @file
/// The angle of an undirected axis (a line contact's, a prism's), folded into (−π/2, π/2].

#include <cmath>

namespace vtp {

inline double FoldAxis(double angle_rad) {
  double a = std::remainder(angle_rad, M_PI);  // [−π/2, π/2]
  if (a <= -M_PI / 2) a += M_PI;
  return a;
}

}  // namespace vtp
