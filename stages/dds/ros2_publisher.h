#pragma once
/// @file
/// ROS 2 output for a `publish:` entry with `ros2: true` (DdsPublish): the in-process
/// payload is converted to the standard ROS 2 message and written on "rt/<topic>" with
/// the ROS 2 DDS type name and the XCDR1 layout rosidl defines, so ROS 2 nodes subscribe
/// with no bridge. Mappings:
///   Twist      → geometry_msgs/msg/TwistStamped   (geometry_msgs::msg::dds_::TwistStamped_)
///   MarkerPose → geometry_msgs/msg/PoseStamped    (X_WO when known, else X_CO)
///   ContactSet → geometry_msgs/msg/WrenchStamped  (total contact force on the sensor)

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "dds/participant.h"
#include "dds/qos_profile.h"
#include "pipeline/stage.h"

namespace vtp::io {

class Ros2Publisher {
 public:
  virtual ~Ros2Publisher() = default;
  /// Reads the oldest message waiting on `input` (a port of the publisher's in-process
  /// type, made by its WireType), converts it and writes it, header.stamp being its
  /// stamp_ns + `utc_offset_ns` (UTC in a real-time run). False when nothing waits.
  virtual bool PublishNext(InputPortBase& input, std::int64_t utc_offset_ns) = 0;
  /// The ROS 2 type name written, e.g. "geometry_msgs::msg::dds_::TwistStamped_".
  virtual std::string_view ros2_type_name() const = 0;
};

/// A publisher on "rt/" + `topic` for in-process type `type_name`, or nullptr when the
/// type has no ROS 2 mapping (see Ros2MappableTypes()). `frame_id` fills header.frame_id.
/// `participant` must outlive it.
std::unique_ptr<Ros2Publisher> MakeRos2Publisher(std::string_view type_name,
                                                 dds::Participant& participant,
                                                 std::string_view topic, const dds::QosProfile& qos,
                                                 std::string_view frame_id);

/// "ContactSet, MarkerPose, Twist", for error messages.
std::string Ros2MappableTypes();

}  // namespace vtp::io
