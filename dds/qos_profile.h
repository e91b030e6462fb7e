#pragma once
/// @file
/// QoS profiles by name, as graph files and `vtpipe echo` name them (docs/design.md).
///
///   sensor:  best effort, keep last `depth`, volatile. Live data where the newest sample
///            matters and a lost one is replaced by the next (ROS 2's sensor-data profile).
///   command: reliable, keep last `depth`, volatile: ROS 2's default profile, the `cmd_vel`
///            convention, for commands and states a controller acts on; a ROS 2 reader
///            with the default profile and one with the sensor-data profile both match.
///   state:  reliable, transient local, keep last `depth`. Slow, stateful topics that a
///           late-joining reader must still see (its writer keeps the last `depth`).
///
/// ```yaml
/// publish:
///   - {from: fusion.twist, topic: vtp/left/twist, qos: sensor}
/// ```

#include <string>
#include <string_view>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace vtp::dds {

enum class Reliability { kBestEffort, kReliable };
enum class Durability { kVolatile, kTransientLocal };

/// A named QoS choice, independent of Fast DDS types so that configs and tests can hold it.
struct QosProfile {
  std::string name;
  Reliability reliability = Reliability::kBestEffort;
  Durability durability = Durability::kVolatile;
  int depth = 1;  ///< keep-last history depth, 1..kMaxQosDepth
};

/// Allowed profile names, for messages and `vtpipe` help.
inline constexpr std::string_view kQosProfileNames = "sensor, command, state";
/// Largest keep-last depth accepted.
inline constexpr int kMaxQosDepth = 10000;

/// The profile called `name` with history `depth`. Throws ConfigError (field "qos")
/// naming the value and the allowed names for an unknown name, and (field "depth") for a
/// depth outside 1..kMaxQosDepth.
QosProfile QosProfileByName(std::string_view name, int depth = 1);

/// Writer QoS for `profile`. Besides the profile's own policies: data sharing off (the
/// chosen transport carries every sample), a dynamic history memory policy (payloads
/// are sized per sample, never preallocated at the type's maximum) and, when reliable,
/// a 100 ms heartbeat so that a lost fragment is repaired within one control period or
/// so rather than Fast DDS's default 3 s.
eprosima::fastdds::dds::DataWriterQos ToDataWriterQos(const QosProfile& profile);

/// Reader QoS for `profile`, with the same data sharing and memory choices.
eprosima::fastdds::dds::DataReaderQos ToDataReaderQos(const QosProfile& profile);

}  // namespace vtp::dds
