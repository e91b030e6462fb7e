#pragma once
/// @file
/// What DdsPublish and DdsSubscribe share: checking the endpoint parameters (type, topic,
/// qos, depth, domain_id, transport) with messages that name the field, and turning
/// them into the wire type, QoS profile and participant options.

#include <string>

#include "dds/participant.h"
#include "dds/qos_profile.h"
#include "wire/wire_type.h"

namespace vtp::io {

struct DdsEndpoint {
  const WireType* wire = nullptr;
  dds::QosProfile qos;
  dds::ParticipantOptions participant;
};

/// The QoS profile `qos: auto` gives a stream of in-process type `type`: `command` (reliable,
/// volatile: what a ROS 2 reader with the default profile expects, the cmd_vel
/// convention) for commands and the states a controller acts on (Twist, GripperCommand,
/// PlantCommand, FusionState, PhaseEvent, TactileEvent, ServoStatus, ServoEvent,
/// TactileServoStatus); `sensor` (best effort, as ROS 2's sensor-data profile) for the
/// high-rate sensor streams, everything else.
std::string_view AutoQosProfile(std::string_view type);

/// Throws ConfigError naming the field: an unknown `type` (listing WireTypeNames()), an
/// empty `topic`, an unknown qos or transport, a depth or domain id out of range. `qos`
/// "auto" is AutoQosProfile(type).
DdsEndpoint ResolveDdsEndpoint(const std::string& topic, const std::string& type,
                               const std::string& qos, int depth, int domain_id,
                               const std::string& transport);

/// The wire type called `type`, or ConfigError (field "type") listing the known ones.
const WireType& WireTypeOrThrow(const std::string& type);

}  // namespace vtp::io
