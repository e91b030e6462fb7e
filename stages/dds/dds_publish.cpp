#include "stages/dds/dds_publish.h"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <sstream>

#include "dds/participant_cache.h"
#include "pipeline/config_error.h"

namespace vtp::io {
namespace {

/// Whether `type` is one of the comma-separated names in Ros2MappableTypes().
bool IsRos2Mappable(const std::string& type) {
  std::stringstream list(Ros2MappableTypes());
  std::string name;
  while (std::getline(list, name, ',')) {
    const auto first = name.find_first_not_of(' ');
    if (first != std::string::npos && name.substr(first) == type) return true;
  }
  return false;
}

/// Writes a message's encoding straight into the DDS payload: no buffer, no copy.
class PayloadEncoder final : public dds::OctetEncoder {
 public:
  explicit PayloadEncoder(const WireEncoding& encoding) : encoding_(encoding) {}
  std::size_t size() const override { return encoding_.size(); }
  void EncodeTo(std::uint8_t* out) const override { encoding_.EncodeTo(out); }

 private:
  const WireEncoding& encoding_;
};

}  // namespace

void DdsPublishParams::Check(ParamCheck& c) const {
  c.Parses([this] { ResolveDdsEndpoint(topic, type, qos, depth, domain_id, transport); });
  c.Parses([this] { dds::ParseDiscoveryServers(discovery_server, "discovery_server"); });
  c.Require(!ros2 || IsRos2Mappable(type), "ros2", true,
            "type " + type + " has no ROS 2 mapping; mappable: " + Ros2MappableTypes());
  c.Parses([this] { dds::CheckSecurityFiles(security, dds::StageFieldName); });
}

DdsPublish::DdsPublish(const Params& p) : p_(p), wire_(&WireTypeOrThrow(p.type)) {
  in_ = wire_->MakeInput(*this, "in");
}

DdsPublish::~DdsPublish() {
  ros2_.reset();
  writer_.reset();
}

std::string DdsPublish::dds_type_name() const {
  if (ros2_) return std::string(ros2_->ros2_type_name());
  return wire_->dds_type_name();
}

void DdsPublish::Start() {
  // The prototype the catalog builds from defaults never starts, so an empty topic is
  // caught by Validate before a real instance gets here.
  const DdsEndpoint endpoint =
      ResolveDdsEndpoint(p_.topic, p_.type, p_.qos, p_.depth, p_.domain_id, p_.transport);
  qos_ = endpoint.qos;
  participant_options_ = endpoint.participant;
  participant_options_.security = p_.security;
  participant_options_.discovery =
      dds::ParseDiscoveryServers(p_.discovery_server, "discovery_server");
  source_ = name() + ".in";
  if (const EdgeBase* edge = in_->edge()) {
    const std::string& edge_name = edge->name();  // "producer.port->this.in"
    source_ = edge_name.substr(0, edge_name.find("->"));
  }
  participant_ = dds::SharedParticipant(participant_options_);
  if (p_.ros2) {
    ros2_ = MakeRos2Publisher(p_.type, *participant_, p_.topic, qos_, p_.frame_id);
    Require(ros2_ != nullptr, "ros2", "true",
            "type " + p_.type + " has no ROS 2 mapping; mappable: " + Ros2MappableTypes());
  } else {
    writer_ =
        std::make_unique<dds::BytesWriter>(*participant_, p_.topic, wire_->dds_type_name(), qos_);
  }
}

void DdsPublish::Process() {
  if (!in_->HasData()) return;
  const bool publish = arrived_ % static_cast<std::uint64_t>(p_.decimation) == 0;
  ++arrived_;
  if (!publish) {
    if (wire_->Discard(*in_)) decimated_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (ros2_) {
    if (ros2_->PublishNext(*in_, UtcOffsetNs())) published_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const WireEncoding* encoding =
      wire_->ReadEncoding(*in_, source_, p_.frame_id, envelope_, UtcOffsetNs());
  if (encoding == nullptr) return;
  if (writer_->Write(PayloadEncoder(*encoding))) {
    published_.fetch_add(1, std::memory_order_relaxed);
  } else {
    write_failures_.fetch_add(1, std::memory_order_relaxed);
    CountBadInput();
  }
}

void DdsPublish::Stop() {
  // Give reliable readers the tail of the stream before the process goes.
  if (writer_ && qos_.reliability == dds::Reliability::kReliable)
    writer_->WaitForAcknowledgments(std::chrono::milliseconds(2000));
}

}  // namespace vtp::io
