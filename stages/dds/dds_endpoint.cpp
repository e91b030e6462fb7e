#include "stages/dds/dds_endpoint.h"

#include "pipeline/config_error.h"

namespace vtp::io {

const WireType& WireTypeOrThrow(const std::string& type) {
  const WireType* wire = FindWireType(type);
  Require(wire != nullptr, "type", "'" + type + "'",
          "no wire type of that name; known: " + WireTypeNames());
  return *wire;
}

std::string_view AutoQosProfile(std::string_view type) {
  static constexpr std::string_view kCommandLike[] = {
      "Twist",        "GripperCommand", "PlantCommand", "FusionState",       "PhaseEvent",
      "TactileEvent", "ServoStatus",    "ServoEvent",   "TactileServoStatus"};
  for (std::string_view t : kCommandLike) {
    if (t == type) return "command";
  }
  return "sensor";
}

DdsEndpoint ResolveDdsEndpoint(const std::string& topic, const std::string& type,
                               const std::string& qos, int depth, int domain_id,
                               const std::string& transport) {
  DdsEndpoint endpoint;
  endpoint.wire = &WireTypeOrThrow(type);
  Require(!topic.empty(), "topic", "''", "a DDS topic name is required, e.g. vtp/left/contacts");
  Require(topic.find_first_of(" \t\n*?[]") == std::string::npos, "topic", "'" + topic + "'",
          "a DDS topic name has no blanks or wildcards");
  endpoint.qos = dds::QosProfileByName(qos == "auto" ? AutoQosProfile(type) : qos, depth);
  endpoint.participant.transport = dds::ParseTransport(transport);
  endpoint.participant.domain_id = dds::ResolveDomainId(domain_id);
  return endpoint;
}

}  // namespace vtp::io
