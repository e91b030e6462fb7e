#pragma once
/// @file
/// DdsPublish: a sink that publishes every message (or every Nth) of its input on a DDS
/// topic as protobuf bytes in a CDR sequence<octet> (dds/README.md), with the
/// DDS type name of its wire type ("vtp::ContactSet"); with `ros2: true` it publishes
/// the standard ROS 2 message on "rt/<topic>" instead (stages/dds/ros2_publisher.h).
///
/// A graph's `publish:` entries desugar into stages of this kind named
/// "publish:<topic>", the loader filling `type` from the source port. Written directly:
///
///   contacts_out:
///     kind: DdsPublish
///     params: {topic: vtp/left/contacts, type: ContactSet, qos: sensor, depth: 4}
///   connections:
///     - {from: left_slip.contacts, to: contacts_out.in, capacity: 64, overflow: drop_oldest}
///
/// Ports: in `in` (of `type`, queue). All DDS stages of a process share one participant
/// per (domain, transport) (dds/participant_cache.h), made in Start. Stop waits
/// (up to 2 s) until reliable (`state`) readers acknowledged everything written.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "dds/bytes_writer.h"
#include "dds/participant.h"
#include "pipeline/params.h"
#include "pipeline/stage.h"
#include "stages/dds/dds_endpoint.h"
#include "stages/dds/ros2_publisher.h"
#include "wire/wire_type.h"

namespace vtp::io {

struct DdsPublishParams {
  std::string topic = "vtp/contacts";
  std::string type = "ContactSet";
  std::string qos = "auto";
  int depth = 4;
  int domain_id = -1;
  std::string transport = "both";
  std::string discovery_server;
  int decimation = 1;
  bool ros2 = false;
  std::string frame_id;
  dds::SecurityConfig security;  ///< the security_* params; a `security:` section sets them

  template <class V>
  void Visit(V& v) {
    v("topic", topic, "DDS topic, e.g. vtp/left/contacts (rt/ is prefixed for ros2)");
    v("type", type, "in-process type of the input (ContactSet, Twist, ...)");
    v("qos", qos,
      "QoS profile: auto (by type: command for commands and states, sensor for sensor "
      "streams; dds_endpoint.h), sensor (best effort, volatile), command (reliable, "
      "volatile: ROS 2's default) or state (reliable, transient local)");
    v("depth", depth, "keep-last history depth");
    v("domain_id", domain_id, "DDS domain id 0..232; -1: $VTP_DDS_DOMAIN, else 0");
    v("transport", transport, "shm, udp or both (same-host samples still sent once)");
    v("discovery_server", discovery_server, dds::kDiscoveryServerParamDoc);
    v("decimation", decimation, "publish every Nth message, drop the others").AtLeast(1);
    v("ros2", ros2, "publish the standard ROS 2 type on rt/<topic> instead of protobuf");
    v("frame_id", frame_id, "frame_id written in the message header");
    dds::VisitSecurityParams(v, security);
  }
  /// The endpoint (ResolveDdsEndpoint's rules), ros2 needing a mappable type, and the
  /// security files (dds::CheckSecurityFiles).
  void Check(ParamCheck& c) const;
};

class DdsPublish final : public StageOf<DdsPublish> {
 public:
  using Params = DdsPublishParams;
  static constexpr std::string_view kKind = "DdsPublish";
  static constexpr std::string_view kDoc =
      "publishes its input on a DDS topic as protobuf bytes (type name vtp::<Type>), every "
      "Nth message with decimation, or as the standard ROS 2 type on rt/<topic> with ros2";

  explicit DdsPublish(const Params& p);
  ~DdsPublish() override;
  void Start() override;
  void Process() override;
  void Stop() override;

  InputPortBase& in() { return *in_; }

  /// Samples written to DDS.
  std::uint64_t published() const { return published_.load(std::memory_order_relaxed); }
  /// Messages dropped by decimation.
  std::uint64_t decimated() const { return decimated_.load(std::memory_order_relaxed); }
  /// Writes Fast DDS refused (or payloads above the size limit).
  std::uint64_t write_failures() const { return write_failures_.load(std::memory_order_relaxed); }
  /// Readers matched now (0 before Start).
  int matched_readers() const { return writer_ ? writer_->matched_readers() : 0; }
  /// The DDS type name written: "vtp::<Message>", or the ROS 2 type name.
  std::string dds_type_name() const;

 private:
  Params p_;
  const WireType* wire_;
  dds::QosProfile qos_;
  dds::ParticipantOptions participant_options_;
  std::unique_ptr<InputPortBase> in_;
  std::string source_;  // "stage.port" of the producer
  WireEnvelope envelope_;
  std::uint64_t arrived_ = 0;
  std::shared_ptr<dds::Participant> participant_;  // outlives writer_ and ros2_
  std::unique_ptr<dds::BytesWriter> writer_;
  std::unique_ptr<Ros2Publisher> ros2_;
  std::atomic<std::uint64_t> published_{0};
  std::atomic<std::uint64_t> decimated_{0};
  std::atomic<std::uint64_t> write_failures_{0};
};

}  // namespace vtp::io
