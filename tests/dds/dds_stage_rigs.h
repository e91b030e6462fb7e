#pragma once
/// @file
/// DdsPublish and DdsSubscribe on a test bench: each wired to a feeder or collector of
/// protobuf bytes (wire_test_rig.h), on simulated time unless given another clock, on
/// this test process's domain (dds_test_util.h).

#include <functional>
#include <memory>
#include <string>

#include "pipeline/clock.h"
#include "stages/dds/dds_publish.h"
#include "stages/dds/dds_subscribe.h"
#include "tests/dds/dds_test_util.h"
#include "tests/dds/wire_test_rig.h"

namespace vtp::io::testing {

using dds::testing::TestDomain;
using dds::testing::WaitUntil;

inline DdsPublishParams PublishParams(const std::string& type, const std::string& topic,
                                      const std::string& transport,
                                      const std::string& qos = "state", int depth = 64) {
  DdsPublishParams p;
  p.topic = topic;
  p.type = type;
  p.qos = qos;
  p.depth = depth;
  p.domain_id = TestDomain();
  p.transport = transport;
  return p;
}

inline DdsSubscribeParams SubscribeParams(const std::string& type, const std::string& topic,
                                          const std::string& transport,
                                          const std::string& qos = "state", int depth = 64) {
  DdsSubscribeParams p;
  p.topic = topic;
  p.type = type;
  p.qos = qos;
  p.depth = depth;
  p.domain_id = TestDomain();
  p.transport = transport;
  return p;
}

/// A feeder wired to a DdsPublish, on simulated time unless given another clock.
struct PublishRig {
  PublishRig(const WireType& wire, const DdsPublishParams& p, const Clock* run_clock = nullptr)
      : feeder(wire), publish(p) {
    feeder.set_name("feeder");
    publish.set_name("publish:" + p.topic);
    feeder.set_clock(run_clock != nullptr ? run_clock : &clock);
    publish.set_clock(run_clock != nullptr ? run_clock : &clock);
    edge = ConnectPorts(feeder.out(), publish.in(), 4096, Overflow::kDropNewest);
  }
  /// Feeds `bytes` and lets the publisher handle it.
  bool Send(const std::string& bytes) {
    if (!feeder.Emit(bytes)) return false;
    while (publish.in().HasData()) publish.Process();
    return true;
  }
  SimulatedClock clock;
  WireFeeder feeder;
  DdsPublish publish;
  std::unique_ptr<EdgeBase> edge;
};

/// A DdsSubscribe wired to a collector, on simulated time unless given another clock.
struct SubscribeRig {
  SubscribeRig(const WireType& wire, const DdsSubscribeParams& p, const Clock* run_clock = nullptr)
      : subscribe(p), collector(wire) {
    subscribe.set_name("subscribe");
    collector.set_name("collector");
    subscribe.set_clock(run_clock != nullptr ? run_clock : &clock);
    collector.set_clock(run_clock != nullptr ? run_clock : &clock);
    edge = ConnectPorts(subscribe.out(), collector.in(), 4096, Overflow::kDropNewest);
  }
  void Poll() {
    subscribe.Process();
    collector.Collect();
  }
  /// Polls until `n` samples arrived (or the timeout); true when they did.
  bool WaitFor(
      std::size_t n, const std::function<bool()>& give_up = [] { return false; }) {
    return WaitUntil([&] {
             Poll();
             return collector.received().size() >= n || give_up();
           }) &&
           collector.received().size() >= n;
  }
  SimulatedClock clock;
  DdsSubscribe subscribe;
  WireCollector collector;
  std::unique_ptr<EdgeBase> edge;
};

}  // namespace vtp::io::testing
