#pragma once
/// @file
/// The ROS 2 messages vtpipe publishes (geometry_msgs TwistStamped, PoseStamped,
/// WrenchStamped and what they contain), as plain structs with the field names and
/// order of their .msg definitions. The wire layout is in geometry_msgs_cdr.h.

#include <cstdint>
#include <string>
#include <string_view>

namespace vtp::dds::ros2 {

/// builtin_interfaces/msg/Time.
struct Time {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;  ///< 0..999999999
};

/// Splits nanoseconds into (sec, nanosec) with nanosec in 0..999999999, as rclcpp does
/// (floor division, so a negative time has sec < 0 and a positive nanosec). Seconds
/// outside int32 saturate.
Time TimeFromNs(std::int64_t ns);

/// std_msgs/msg/Header.
struct Header {
  Time stamp;
  std::string frame_id;
};

/// geometry_msgs/msg/Vector3 (also used for Point: same fields, same layout).
struct Vector3 {
  double x = 0;
  double y = 0;
  double z = 0;
};
using Point = Vector3;

/// geometry_msgs/msg/Quaternion (default: identity, as ROS 2).
struct Quaternion {
  double x = 0;
  double y = 0;
  double z = 0;
  double w = 1;
};

/// geometry_msgs/msg/Pose, Twist, Wrench.
struct Pose {
  Point position;
  Quaternion orientation;
};
struct Twist {
  Vector3 linear;   ///< m/s
  Vector3 angular;  ///< rad/s
};
struct Wrench {
  Vector3 force;   ///< N
  Vector3 torque;  ///< N·m
};

/// The DDS type names follow rosidl's mapping: package::msg::dds_::Name_.
struct TwistStamped {
  static constexpr std::string_view kRos2TypeName = "geometry_msgs::msg::dds_::TwistStamped_";
  Header header;
  Twist twist;
};
struct PoseStamped {
  static constexpr std::string_view kRos2TypeName = "geometry_msgs::msg::dds_::PoseStamped_";
  Header header;
  Pose pose;
};
struct WrenchStamped {
  static constexpr std::string_view kRos2TypeName = "geometry_msgs::msg::dds_::WrenchStamped_";
  Header header;
  Wrench wrench;
};

/// ROS 2 topic names map to DDS topics with this prefix ("rt/" + "tool/twist").
inline constexpr std::string_view kRos2TopicPrefix = "rt/";

}  // namespace vtp::dds::ros2
