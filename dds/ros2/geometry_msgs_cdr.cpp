#include "dds/ros2/geometry_msgs_cdr.h"

#include <limits>

namespace vtp::dds::ros2 {
namespace {

using eprosima::fastcdr::Cdr;

void Write(Cdr& cdr, const Header& h) { cdr << h.stamp.sec << h.stamp.nanosec << h.frame_id; }
void Write(Cdr& cdr, const Vector3& v) { cdr << v.x << v.y << v.z; }
void Write(Cdr& cdr, const Quaternion& q) { cdr << q.x << q.y << q.z << q.w; }

void Read(Cdr& cdr, Header& h) { cdr >> h.stamp.sec >> h.stamp.nanosec >> h.frame_id; }
void Read(Cdr& cdr, Vector3& v) { cdr >> v.x >> v.y >> v.z; }
void Read(Cdr& cdr, Quaternion& q) { cdr >> q.x >> q.y >> q.z >> q.w; }

}  // namespace

Time TimeFromNs(std::int64_t ns) {
  constexpr std::int64_t kNsPerS = 1'000'000'000;
  std::int64_t sec = ns / kNsPerS;
  std::int64_t rem = ns % kNsPerS;
  if (rem < 0) {
    rem += kNsPerS;
    --sec;
  }
  constexpr std::int64_t kMin = std::numeric_limits<std::int32_t>::min();
  constexpr std::int64_t kMax = std::numeric_limits<std::int32_t>::max();
  if (sec < kMin) return {static_cast<std::int32_t>(kMin), 0};
  if (sec > kMax) return {static_cast<std::int32_t>(kMax), 999'999'999u};
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(rem)};
}

void Serialize(Cdr& cdr, const TwistStamped& m) {
  Write(cdr, m.header);
  Write(cdr, m.twist.linear);
  Write(cdr, m.twist.angular);
}
void Serialize(Cdr& cdr, const PoseStamped& m) {
  Write(cdr, m.header);
  Write(cdr, m.pose.position);
  Write(cdr, m.pose.orientation);
}
void Serialize(Cdr& cdr, const WrenchStamped& m) {
  Write(cdr, m.header);
  Write(cdr, m.wrench.force);
  Write(cdr, m.wrench.torque);
}

void Deserialize(Cdr& cdr, TwistStamped& m) {
  Read(cdr, m.header);
  Read(cdr, m.twist.linear);
  Read(cdr, m.twist.angular);
}
void Deserialize(Cdr& cdr, PoseStamped& m) {
  Read(cdr, m.header);
  Read(cdr, m.pose.position);
  Read(cdr, m.pose.orientation);
}
void Deserialize(Cdr& cdr, WrenchStamped& m) {
  Read(cdr, m.header);
  Read(cdr, m.wrench.force);
  Read(cdr, m.wrench.torque);
}

}  // namespace vtp::dds::ros2
