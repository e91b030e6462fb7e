#pragma once
/// @file
/// The median of a sample (the upper of the two middle values for an even count; 0 when
/// empty), by partial sort of a copy.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace vtp {

inline double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace vtp
