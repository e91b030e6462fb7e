// The `Subscriber<M>` API as a client of a discovery server, for
// discovery_server_netns_test.sh: subscribes to vtp.v1.ContactSet samples on TOPIC,
// discovering through SERVERS (dds/discovery_server.h) over UDP, and exits 0 once COUNT
// samples parsed, 1 after TIMEOUT_S seconds without them (saying how many came).
//
//   discovery_subscriber TOPIC COUNT DOMAIN SERVERS TIMEOUT_S

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <thread>

#include "dds/discovery_server.h"
#include "dds/subscriber.h"
#include "vtp/tactile.pb.h"

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: discovery_subscriber TOPIC COUNT DOMAIN SERVERS TIMEOUT_S\n");
    return 2;
  }
  try {
    const unsigned long count = std::strtoul(argv[2], nullptr, 10);
    vtp::dds::SubscriberOptions options;
    options.domain_id = std::atoi(argv[3]);
    options.transport = vtp::dds::Transport::kUdp;
    options.discovery = vtp::dds::ParseDiscoveryServers(argv[4], "SERVERS");
    vtp::dds::Subscriber<vtp::v1::ContactSet> subscriber(
        argv[1], [](const vtp::v1::ContactSet&, const vtp::dds::SampleMeta&) {}, options);
    const auto start = std::chrono::steady_clock::now();
    const auto deadline = start + std::chrono::duration<double>(std::atof(argv[5]));
    while (subscriber.received() < count && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const double waited_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("discovery_subscriber: %llu of %lu ContactSet samples on %s in %.2f s\n",
                static_cast<unsigned long long>(subscriber.received()), count, argv[1], waited_s);
    return subscriber.received() >= count ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "discovery_subscriber: %s\n", e.what());
    return 1;
  }
}
