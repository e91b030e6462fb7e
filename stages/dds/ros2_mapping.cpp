#include "stages/dds/ros2_mapping.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vtp::io {
namespace {

namespace r2 = dds::ros2;

void SetHeader(std::int64_t stamp_ns, std::string_view frame_id, std::string_view fallback,
               r2::Header& header) {
  header.stamp = r2::TimeFromNs(stamp_ns);
  header.frame_id.assign(frame_id.empty() ? fallback : frame_id);
}

r2::Vector3 ToVector3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

bool ToRos2(const Twist& twist, std::int64_t stamp_ns, std::string_view frame_id,
            r2::TwistStamped& out) {
  const std::string_view fallback =
      twist.expressed_in.empty() ? twist.base.view() : twist.expressed_in.view();
  SetHeader(stamp_ns, frame_id, fallback, out.header);
  out.twist.linear = ToVector3(twist.linear_m_s);
  out.twist.angular = ToVector3(twist.angular_rad_s);
  return true;
}

bool ToRos2(const MarkerPose& pose, std::int64_t stamp_ns, std::string_view frame_id,
            r2::PoseStamped& out) {
  if (!pose.valid) return false;
  const Pose3& X = pose.has_world ? pose.X_WO : pose.X_CO;
  const std::string fallback =
      pose.has_world ? std::string("world") : "camera_" + std::to_string(pose.camera_id);
  SetHeader(stamp_ns, frame_id, fallback, out.header);
  out.pose.position = ToVector3(X.translation_m);
  const Eigen::Quaterniond q = X.rotation.normalized();
  out.pose.orientation = {q.x(), q.y(), q.z(), q.w()};
  return true;
}

bool ToRos2(const ContactSet& contacts, std::int64_t stamp_ns, std::string_view frame_id,
            r2::WrenchStamped& out) {
  SetHeader(stamp_ns, frame_id, "tactile_" + std::to_string(contacts.sensor_id), out.header);
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  const int count = std::clamp<int>(contacts.count, 0, ContactSet::kMaxContacts);
  for (int i = 0; i < count; ++i) {
    const ContactSet::Contact& c = contacts.contacts[static_cast<std::size_t>(i)];
    const Eigen::Vector3d f =
        c.force_n * Eigen::Vector3d(std::sin(c.phi_rad), 0.0, std::cos(c.phi_rad));
    force += f;
    torque += Eigen::Vector3d(c.x_m, c.y_m, 0.0).cross(f);
  }
  out.wrench.force = ToVector3(force);
  out.wrench.torque = ToVector3(torque);
  return true;
}

}  // namespace vtp::io
