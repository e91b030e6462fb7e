// A publisher process for the fault tests (dds_restart_test): a DdsPublish stage that
// writes ContactSets with origin_ns FIRST, FIRST + 1, ... every PERIOD_MS, COUNT of them
// (0: until killed), then prints "published N" and stays alive (its transient-local
// history with it) until killed, at most kLingerS seconds (no orphan outlives a test).
//
//   fault_publisher TOPIC DOMAIN QOS DEPTH TRANSPORT FIRST COUNT PERIOD_MS

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>
#include <thread>

#include "pipeline/clock.h"
#include "stages/dds/dds_publish.h"
#include "tests/dds/contact_set_bytes.h"
#include "tests/dds/wire_test_rig.h"

constexpr int kLingerS = 120;

int main(int argc, char** argv) {
  if (argc != 9) {
    std::fprintf(stderr,
                 "usage: fault_publisher TOPIC DOMAIN QOS DEPTH TRANSPORT FIRST COUNT PERIOD_MS\n");
    return 2;
  }
  try {
    vtp::io::DdsPublishParams p;
    p.topic = argv[1];
    p.type = "ContactSet";
    p.domain_id = std::atoi(argv[2]);
    p.qos = argv[3];
    p.depth = std::atoi(argv[4]);
    p.transport = argv[5];
    const long long first = std::atoll(argv[6]);
    const long long count = std::atoll(argv[7]);
    const auto period = std::chrono::milliseconds(std::atoi(argv[8]));

    const vtp::io::WireType& wire = *vtp::io::FindWireType("ContactSet");
    vtp::SimulatedClock clock;
    vtp::io::testing::WireFeeder feeder(wire);
    vtp::io::DdsPublish publish(p);
    feeder.set_name("feeder");
    publish.set_name("fault_publisher");
    feeder.set_clock(&clock);
    publish.set_clock(&clock);
    std::unique_ptr<vtp::EdgeBase> edge =
        vtp::ConnectPorts(feeder.out(), publish.in(), 16, vtp::Overflow::kDropNewest);
    publish.Start();
    for (long long i = 0; count == 0 || i < count; ++i) {
      clock.Set((first + i) * 1000);
      if (!feeder.Emit(vtp::io::testing::ContactSetBytes(2, first + i))) return 1;
      while (publish.in().HasData()) publish.Process();
      std::this_thread::sleep_for(period);
    }
    std::printf("published %llu\n", static_cast<unsigned long long>(publish.published()));
    std::fflush(stdout);
    std::this_thread::sleep_for(std::chrono::seconds(kLingerS));  // the test kills it first
    publish.Stop();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fault_publisher: %s\n", e.what());
    return 1;
  }
}
