#include "stages/visual_servo/visual_params.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/fixed_string.h"
#include "pipeline/number_list.h"

namespace vtp::visual {

Eigen::Vector3d ParseVector3(const std::string& text, const std::string& field) {
  const std::vector<double> v = ParseNumberList(text, field, 3);
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d ParseDirection(const std::string& text, const std::string& field, bool allow_zero) {
  const Eigen::Vector3d v = ParseVector3(text, field);
  if (allow_zero && v.norm() == 0) return v;
  Require(v.norm() > 1e-9, field, '"' + text + '"',
          allow_zero ? "must be a direction or \"0 0 0\"" : "must be a non-zero direction");
  return v.normalized();
}

Eigen::Isometry3d ParsePose(const std::string& xyz, const std::string& quat_wxyz,
                            const std::string& xyz_field, const std::string& quat_field) {
  const Eigen::Vector3d t = ParseVector3(xyz, xyz_field);
  const std::vector<double> q = ParseNumberList(quat_wxyz, quat_field, 4);
  const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
  Require(std::abs(rotation.norm() - 1.0) < 1e-3, quat_field, '"' + quat_wxyz + '"',
          "must be a unit quaternion (norm within 1e-3 of 1)");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = rotation.normalized().toRotationMatrix();
  X.translation() = t;
  return X;
}

bool IsVector3(const std::string& text) {
  try {
    ParseVector3(text, "");
    return true;
  } catch (const ConfigError&) {
    return false;
  }
}

bool IsDirection(const std::string& text, bool allow_zero) {
  try {
    ParseDirection(text, "", allow_zero);
    return true;
  } catch (const ConfigError&) {
    return false;
  }
}

bool IsUnitQuaternion(const std::string& text) {
  try {
    const std::vector<double> q = ParseNumberList(text, "", 4);
    return std::abs(Eigen::Quaterniond(q[0], q[1], q[2], q[3]).norm() - 1.0) < 1e-3;
  } catch (const ConfigError&) {
    return false;
  }
}

bool IsFrameName(const std::string& name) {
  return !name.empty() && name.size() <= FixedString<32>::kCapacity;
}

CentroidResult ContactCentroid(const ContactSet& set, Eigen::Vector3d& p_c_S_m) {
  const int n = std::clamp(set.count, 0, ContactSet::kMaxContacts);
  double total = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const ContactSet::Contact& c = set.contacts[static_cast<std::size_t>(k)];
    if (!std::isfinite(c.x_m) || !std::isfinite(c.y_m) || !std::isfinite(c.force_n)) {
      return CentroidResult::kNotFinite;
    }
    if (c.force_n <= 0) continue;
    sum += c.force_n * Eigen::Vector3d(c.x_m, c.y_m, 0);
    total += c.force_n;
  }
  if (total <= 0) return CentroidResult::kNoContact;
  p_c_S_m = sum / total;
  return CentroidResult::kOk;
}

}  // namespace vtp::visual
