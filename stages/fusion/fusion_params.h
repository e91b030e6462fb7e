#pragma once
/// @file
/// Parsing and checking of the fusion stages' list parameters. Each throws ConfigError
/// naming the field, the value and the rule.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vtp {

/// `values` must hold exactly `count` finite numbers.
void RequireFiniteList(const std::vector<double>& values, std::size_t count,
                       const std::string& field);
/// ... each also ≥ 0.
void RequireNonNegativeList(const std::vector<double>& values, std::size_t count,
                            const std::string& field);
/// A projector diagonal: 6 entries, each 0 or 1.
void RequireProjector(const std::vector<double>& values, const std::string& field);
/// A frame name that fits a Twist's FixedString<32>.
void RequireFrameName(const std::string& name, const std::string& field);

/// X from `xyz` (3 numbers, m) and `quat_wxyz` (4 numbers, unit within 1e-3).
Eigen::Isometry3d PoseFromLists(const std::vector<double>& xyz,
                                const std::vector<double>& quat_wxyz, const std::string& xyz_field,
                                const std::string& quat_field);

template <int N>
Eigen::Matrix<double, N, 1> ToVector(const std::vector<double>& values) {
  Eigen::Matrix<double, N, 1> v = Eigen::Matrix<double, N, 1>::Zero();
  for (int i = 0; i < N && i < static_cast<int>(values.size()); ++i) {
    v[i] = values[static_cast<std::size_t>(i)];
  }
  return v;
}

}  // namespace vtp
