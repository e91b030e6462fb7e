#pragma once
/// @file
/// Checking and parsing of the fusion stages' list parameters.

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vtp {

/// Rules of the fusion stages' list parameters, for Satisfies in Visit:
///   v("kp", kp, doc).Satisfies(NonNegativeListRule(4), IsNonNegativeList(4));
/// `values` holds exactly `count` finite numbers.
bool FiniteList(const std::vector<double>& values, std::size_t count);
/// ... each also >= 0.
bool NonNegativeList(const std::vector<double>& values, std::size_t count);
/// A projector diagonal: 6 entries, each 0 or 1.
bool ProjectorList(const std::vector<double>& values);
/// A frame name that fits a Twist's FixedString<32>.
bool FrameName(const std::string& name);
/// 4 finite numbers w x y z whose norm is within 1e-3 of 1.
bool UnitQuaternionList(const std::vector<double>& quat_wxyz);

inline auto IsFiniteList(std::size_t count) {
  return [count](const std::vector<double>& values) { return FiniteList(values, count); };
}
inline auto IsNonNegativeList(std::size_t count) {
  return [count](const std::vector<double>& values) { return NonNegativeList(values, count); };
}
inline std::string FiniteListRule(std::size_t count) {
  return "a list of " + std::to_string(count) + " finite numbers";
}
inline std::string NonNegativeListRule(std::size_t count) {
  return FiniteListRule(count) + ", each >= 0";
}
inline constexpr const char* kProjectorRule =
    "a list of 6 entries, each 0 or 1 (a task projector diagonal)";
inline constexpr const char* kFrameNameRule = "1 to 31 characters";
inline constexpr const char* kUnitQuaternionRule =
    "a unit quaternion [w, x, y, z] (4 finite numbers, norm within 1e-3 of 1)";

/// X from `xyz` (3 numbers, m) and `quat_wxyz` (4 numbers, unit within 1e-3).
/// @throws ConfigError naming the field when they are not.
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
