#include "stages/fusion/fusion_params.h"

#include <cmath>
#include <sstream>

#include "pipeline/config_error.h"
#include "pipeline/fixed_string.h"

namespace vtp {

namespace {

std::string Show(const std::vector<double>& values) {
  std::ostringstream out;
  out << '[';
  for (std::size_t i = 0; i < values.size(); ++i) out << (i ? ", " : "") << values[i];
  out << ']';
  return out.str();
}

}  // namespace

bool FiniteList(const std::vector<double>& values, std::size_t count) {
  if (values.size() != count) return false;
  for (double x : values) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

bool NonNegativeList(const std::vector<double>& values, std::size_t count) {
  if (!FiniteList(values, count)) return false;
  for (double x : values) {
    if (!(x >= 0)) return false;
  }
  return true;
}

bool ProjectorList(const std::vector<double>& values) {
  if (values.size() != 6) return false;
  for (double x : values) {
    if (x != 0 && x != 1) return false;
  }
  return true;
}

bool FrameName(const std::string& name) {
  return !name.empty() && name.size() <= FixedString<32>::kCapacity;
}

bool UnitQuaternionList(const std::vector<double>& quat_wxyz) {
  if (!FiniteList(quat_wxyz, 4)) return false;
  const Eigen::Quaterniond q(quat_wxyz[0], quat_wxyz[1], quat_wxyz[2], quat_wxyz[3]);
  return std::abs(q.norm() - 1.0) < 1e-3;
}

Eigen::Isometry3d PoseFromLists(const std::vector<double>& xyz,
                                const std::vector<double>& quat_wxyz, const std::string& xyz_field,
                                const std::string& quat_field) {
  Require(FiniteList(xyz, 3), xyz_field, Show(xyz), "must be " + FiniteListRule(3));
  Require(UnitQuaternionList(quat_wxyz), quat_field, Show(quat_wxyz),
          std::string("must be ") + kUnitQuaternionRule);
  const Eigen::Quaterniond q(quat_wxyz[0], quat_wxyz[1], quat_wxyz[2], quat_wxyz[3]);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  return X;
}

}  // namespace vtp
