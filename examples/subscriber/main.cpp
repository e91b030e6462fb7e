// contact_subscriber TOPIC [COUNT [TIMEOUT_S]]: prints the ContactSet samples a vtpipe
// graph publishes on TOPIC (a `publish:` entry or a DdsPublish stage), one line each,
// and exits 0 after COUNT samples (default 10), or 1 when TIMEOUT_S (default 30) passes
// first. The DDS domain comes from $VTP_DDS_DOMAIN (default 0).
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>

#include "dds/subscriber.h"
#include "vtp/tactile.pb.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s TOPIC [COUNT [TIMEOUT_S]]\n", argv[0]);
    return 2;
  }
  const std::string topic = argv[1];
  const long count = argc > 2 ? std::strtol(argv[2], nullptr, 10) : 10;
  const long timeout_s = argc > 3 ? std::strtol(argv[3], nullptr, 10) : 30;

  std::mutex mutex;
  std::condition_variable enough;
  long received = 0;
  vtp::dds::Subscriber<vtp::v1::ContactSet> subscriber(
      topic,
      [&](const vtp::v1::ContactSet& set, const vtp::dds::SampleMeta& meta) {
        double force_n = 0;
        for (const auto& c : set.contacts()) force_n += c.force_n();
        std::lock_guard lock(mutex);
        if (received >= count) return;
        std::printf(
            "contact set seq %llu from %s: sensor %u, %d contacts, force %.3f N (dds #%llu)\n",
            static_cast<unsigned long long>(set.header().seq()), set.header().source().c_str(),
            set.sensor_id(), set.contacts_size(), force_n,
            static_cast<unsigned long long>(meta.sequence_number));
        std::fflush(stdout);
        if (++received >= count) enough.notify_all();
      },
      {.qos = "sensor", .depth = 64});
  std::fprintf(stderr, "subscribed to %s (%s)\n", topic.c_str(),
               subscriber.dds_type_name().c_str());

  std::unique_lock lock(mutex);
  const bool done =
      enough.wait_for(lock, std::chrono::seconds(timeout_s), [&] { return received >= count; });
  std::fprintf(stderr, "%ld samples, %llu undecodable\n", received,
               static_cast<unsigned long long>(subscriber.undecodable()));
  return done ? 0 : 1;
}
