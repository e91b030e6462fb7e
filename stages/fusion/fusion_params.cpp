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

void RequireFiniteList(const std::vector<double>& values, std::size_t count,
                       const std::string& field) {
  Require(values.size() == count, field, Show(values),
          "must be a list of " + std::to_string(count) + " numbers");
  for (std::size_t i = 0; i < values.size(); ++i) {
    Require(std::isfinite(values[i]), field, Show(values),
            "entry " + std::to_string(i) + " must be finite");
  }
}

void RequireNonNegativeList(const std::vector<double>& values, std::size_t count,
                            const std::string& field) {
  RequireFiniteList(values, count, field);
  for (std::size_t i = 0; i < values.size(); ++i) {
    Require(values[i] >= 0, field, Show(values), "entry " + std::to_string(i) + " must be >= 0");
  }
}

void RequireProjector(const std::vector<double>& values, const std::string& field) {
  RequireFiniteList(values, 6, field);
  for (std::size_t i = 0; i < values.size(); ++i) {
    Require(values[i] == 0 || values[i] == 1, field, Show(values),
            "entry " + std::to_string(i) + " must be 0 or 1 (a task projector diagonal)");
  }
}

void RequireFrameName(const std::string& name, const std::string& field) {
  Require(!name.empty() && name.size() <= FixedString<32>::kCapacity, field, name,
          "must be 1 to 31 characters");
}

Eigen::Isometry3d PoseFromLists(const std::vector<double>& xyz,
                                const std::vector<double>& quat_wxyz, const std::string& xyz_field,
                                const std::string& quat_field) {
  RequireFiniteList(xyz, 3, xyz_field);
  RequireFiniteList(quat_wxyz, 4, quat_field);
  const Eigen::Quaterniond q(quat_wxyz[0], quat_wxyz[1], quat_wxyz[2], quat_wxyz[3]);
  Require(std::abs(q.norm() - 1.0) < 1e-3, quat_field, Show(quat_wxyz),
          "must be a unit quaternion w x y z (norm within 1e-3 of 1)");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  return X;
}

}  // namespace vtp
