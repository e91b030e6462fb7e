#pragma once
/// @file
/// A DataWriter of one ROS 2 type on "rt/<topic>", so ROS 2 nodes subscribe to `topic`.
///
/// ```cpp
/// vtp::dds::ros2::Ros2Writer<vtp::dds::ros2::TwistStamped> writer(
///     participant, "tool/twist", vtp::dds::QosProfileByName("state", 1));
/// writer.Write(message);
/// ```
///
/// QoS: ROS 2 subscribers default to reliable, volatile, keep last 10; they match a
/// `state` (reliable) writer. A `sensor` (best effort) writer matches only subscribers
/// with best-effort QoS (rclcpp::SensorDataQoS), as in ROS 2 itself.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "dds/participant.h"
#include "dds/qos_profile.h"
#include "dds/ros2/ros2_topic_type.h"

namespace vtp::dds::ros2 {

/// Type-erased part: registers the type (once per participant), creates the topic
/// and the writer.
class Ros2WriterBase {
 public:
  /// Takes ownership of `type` (used only when the participant has no type of that name
  /// yet). Throws ConfigError when `topic` is empty or this participant already has a
  /// topic "rt/<topic>", std::runtime_error when Fast DDS refuses.
  Ros2WriterBase(Participant& participant, std::string_view topic, const QosProfile& qos,
                 eprosima::fastdds::dds::TopicDataType* type);
  ~Ros2WriterBase();
  Ros2WriterBase(const Ros2WriterBase&) = delete;
  Ros2WriterBase& operator=(const Ros2WriterBase&) = delete;

  /// "rt/<topic>".
  const std::string& dds_topic_name() const { return dds_topic_name_; }
  const std::string& type_name() const { return type_name_; }
  int matched_readers() const;
  bool WaitForReaders(int count, std::chrono::milliseconds timeout) const;
  std::uint64_t written() const { return written_; }
  std::uint64_t failed() const { return failed_; }

 protected:
  /// Not thread-safe: one caller at a time (the owning stage).
  bool WriteSample(void* sample);

 private:
  Participant& participant_;
  std::string dds_topic_name_;
  std::string type_name_;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::uint64_t written_ = 0;
  std::uint64_t failed_ = 0;
};

template <class T>
class Ros2Writer final : public Ros2WriterBase {
 public:
  Ros2Writer(Participant& participant, std::string_view topic, const QosProfile& qos)
      : Ros2WriterBase(participant, topic, qos, new Ros2TopicType<T>()) {}
  /// False (counted in failed()) when Fast DDS refuses the sample, e.g. a frame_id
  /// longer than kMaxFrameIdBytes.
  bool Write(const T& message) { return WriteSample(const_cast<T*>(&message)); }
};

}  // namespace vtp::dds::ros2
