#pragma once
/// @file
/// DdsSubscribe: a source that brings samples of a DDS topic into the graph, so a sensor
/// driver or a controller in another process (publishing, say, raw TactileFrame as
/// protobuf bytes with type name "vtp::TactileFrame") feeds the pipeline.
///
///   driver_frames:
///     kind: DdsSubscribe
///     params: {topic: vtp/left/raw, type: TactileFrame, qos: sensor, depth: 16}
///   connections:
///     - {from: driver_frames.out, to: left_calib.raw, capacity: 64, overflow: drop_oldest}
///
/// Fast DDS delivers on its own thread into a bounded backlog; each Process (every
/// poll_period_ms) drains the backlog and emits each sample on `out` with the origin_ns
/// it was published with (same-host peers share the steady clock). A sample that does
/// not decode (bad CDR envelope or bytes that are not a valid message of `type`) is
/// counted as a bad input and skipped. When the backlog is full the oldest waiting
/// sample is dropped and counted in backlog_drops(). Only writers of the same DDS type
/// name match. The source runs until the graph stops; a writer that goes away (killed)
/// and comes back, or a new one, is matched again without a restart.
///
/// Counted samples, not polls: the stats table's `msgs` of a source is what it emitted
/// (pipeline/stats_report.h), and the counters `samples`, `no_origin` and
/// `backlog_drops` are listed under the stage. A sample whose header has no origin_ns
/// (0, as from an application that does not set it) is emitted with the time it
/// entered the graph (the poll that emits it) as its origin and counted in
/// no_origin(): latency downstream is measured from its arrival, not from time 0.
///
/// Ports: out `out` (of `type`).

#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dds/bytes_reader.h"
#include "dds/participant.h"
#include "pipeline/params.h"
#include "pipeline/stage.h"
#include "stages/dds/dds_endpoint.h"
#include "wire/wire_type.h"

namespace vtp::io {

struct DdsSubscribeParams {
  std::string topic = "vtp/contacts";
  std::string type = "ContactSet";
  std::string qos = "sensor";
  int depth = 16;
  int domain_id = -1;
  std::string transport = "both";
  std::string discovery_server;
  double poll_period_ms = 1.0;
  int backlog = 1024;
  dds::SecurityConfig security;  ///< the security_* params; a `security:` section sets them

  template <class V>
  void Visit(V& v) {
    v("topic", topic, "DDS topic to read, e.g. vtp/left/raw");
    v("type", type, "in-process type of the output (the topic's DDS type is vtp::<Message>)");
    v("qos", qos,
      "QoS profile: sensor (best effort, volatile) or state (reliable, transient local)");
    v("depth", depth, "keep-last reader history depth");
    v("domain_id", domain_id, "DDS domain id 0..232; -1: $VTP_DDS_DOMAIN, else 0");
    v("transport", transport, "shm, udp or both (same-host samples still arrive once)");
    v("discovery_server", discovery_server, dds::kDiscoveryServerParamDoc);
    v("poll_period_ms", poll_period_ms, "how often received samples are emitted into the graph")
        .Above(0)
        .AtMost(60000);
    v("backlog", backlog, "samples held between polls; beyond it the oldest is dropped")
        .InRange(1, 1'000'000);
    dds::VisitSecurityParams(v, security);
  }
  /// The endpoint (ResolveDdsEndpoint's rules) and the security files.
  void Check(ParamCheck& c) const;
};

class DdsSubscribe final : public StageOf<DdsSubscribe> {
 public:
  using Params = DdsSubscribeParams;
  static constexpr std::string_view kKind = "DdsSubscribe";
  static constexpr std::string_view kDoc =
      "source: emits the samples of a DDS topic (protobuf bytes, type name vtp::<Type>) into "
      "the graph; undecodable samples are counted as bad inputs and skipped";

  explicit DdsSubscribe(const Params& p);
  ~DdsSubscribe() override;
  std::int64_t period_ns() const override { return period_ns_; }
  void Start() override;
  void Process() override;
  void Stop() override;

  OutputPortBase& out() { return *out_; }

  /// Samples emitted into the graph.
  std::uint64_t emitted() const { return emitted_.load(std::memory_order_relaxed); }
  /// Samples dropped because the backlog was full.
  std::uint64_t backlog_drops() const { return backlog_drops_.load(std::memory_order_relaxed); }
  /// Samples emitted without an origin_ns of their own (given their arrival).
  std::uint64_t no_origin() const { return no_origin_.load(std::memory_order_relaxed); }
  std::vector<NamedCount> ExtraCounters() const override;
  /// Writers matched now (0 before Start).
  int matched_writers() const { return reader_ ? reader_->matched_writers() : 0; }
  std::string dds_type_name() const { return wire_->dds_type_name(); }

 private:
  void OnSample(std::span<const std::uint8_t> bytes);
  void CloseReader();

  Params p_;
  const WireType* wire_;
  std::int64_t period_ns_;
  std::unique_ptr<OutputPortBase> out_;
  WireEnvelope envelope_;
  std::uint64_t undecodable_seen_ = 0;

  std::mutex mutex_;
  std::deque<std::string> pending_;  // guarded by mutex_; filled on the DDS thread
  std::vector<std::string> spare_;   // guarded by mutex_; buffers to reuse
  std::deque<std::string> batch_;    // the stage thread's, swapped with pending_

  std::atomic<std::uint64_t> emitted_{0};
  std::atomic<std::uint64_t> backlog_drops_{0};
  std::atomic<std::uint64_t> no_origin_{0};
  std::shared_ptr<dds::Participant> participant_;  // outlives reader_
  std::unique_ptr<dds::BytesReader> reader_;
};

}  // namespace vtp::io
