// One side of the two-host test (netns_test.sh): publishes or subscribes raw bytes with
// vtp::dds over UDP only, so that what crosses between network namespaces is real RTPS
// traffic on the veth pair.
//
//   netns_peer pub TOPIC COUNT [DOMAIN]   waits for a reader, writes COUNT samples
//                                         (reliable), waits for their acknowledgment
//   netns_peer sub TOPIC COUNT [DOMAIN]   exits 0 once COUNT distinct samples arrived
//   netns_peer contacts TOPIC COUNT [DOMAIN]
//                                         exits 0 once COUNT vtp.v1.ContactSet samples
//                                         (a graph's DdsPublish) parsed, at least one
//                                         with a contact pressing (force_n > 0)
// Both give up after 15 s with exit code 1 and say why.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <set>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "dds/bytes_reader.h"
#include "dds/bytes_writer.h"
#include "dds/participant.h"
#include "dds/qos_profile.h"
#include "vtp/tactile.pb.h"

namespace {

using namespace std::chrono_literals;
constexpr auto kTimeout = 15s;
constexpr const char* kType = "vtp::NetnsTestBytes";

std::vector<std::uint8_t> SampleBytes(std::uint32_t index) {
  std::vector<std::uint8_t> bytes(1000);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i + index);
  bytes[0] = static_cast<std::uint8_t>(index);
  bytes[1] = static_cast<std::uint8_t>(index >> 8);
  return bytes;
}

int Publish(vtp::dds::Participant& participant, const std::string& topic, int count) {
  vtp::dds::BytesWriter writer(participant, topic, kType,
                               vtp::dds::QosProfileByName("state", count));
  if (!writer.WaitForReaders(1, kTimeout)) {
    std::fprintf(stderr, "netns_peer pub: no reader matched on %s within 15 s\n", topic.c_str());
    return 1;
  }
  for (int i = 0; i < count; ++i) {
    writer.Write(SampleBytes(static_cast<std::uint32_t>(i)));
    std::this_thread::sleep_for(5ms);
  }
  if (!writer.WaitForAcknowledgments(kTimeout)) {
    std::fprintf(stderr, "netns_peer pub: samples not acknowledged within 15 s\n");
    return 1;
  }
  std::printf("netns_peer pub: wrote %d samples on %s\n", count, topic.c_str());
  return 0;
}

int Subscribe(vtp::dds::Participant& participant, const std::string& topic, int count) {
  std::mutex mutex;
  std::set<int> seen;
  std::atomic<int> corrupt{0};
  vtp::dds::BytesReader reader(
      participant, topic, kType, vtp::dds::QosProfileByName("state", count),
      [&](std::span<const std::uint8_t> bytes, const vtp::dds::SampleMeta&) {
        const int index = bytes.size() >= 2 ? bytes[0] | bytes[1] << 8 : -1;
        const auto want = SampleBytes(static_cast<std::uint32_t>(index));
        if (index < 0 || !std::equal(bytes.begin(), bytes.end(), want.begin(), want.end())) {
          corrupt.fetch_add(1);
          return;
        }
        std::lock_guard<std::mutex> lock(mutex);
        seen.insert(index);
      });
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (static_cast<int>(seen.size()) >= count) break;
    }
    std::this_thread::sleep_for(5ms);
  }
  std::lock_guard<std::mutex> lock(mutex);
  std::printf("netns_peer sub: received %zu of %d distinct samples on %s (%d corrupt)\n",
              seen.size(), count, topic.c_str(), corrupt.load());
  return static_cast<int>(seen.size()) >= count && corrupt.load() == 0 ? 0 : 1;
}

int SubscribeContacts(vtp::dds::Participant& participant, const std::string& topic, int count) {
  std::atomic<int> parsed{0};
  std::atomic<int> pressing{0};
  std::atomic<int> unparsable{0};
  vtp::dds::BytesReader reader(
      participant, topic, "vtp::ContactSet", vtp::dds::QosProfileByName("sensor", 64),
      [&](std::span<const std::uint8_t> bytes, const vtp::dds::SampleMeta&) {
        vtp::v1::ContactSet set;
        if (!set.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
          unparsable.fetch_add(1);
          return;
        }
        parsed.fetch_add(1);
        for (const auto& c : set.contacts()) {
          if (c.force_n() > 0) {
            pressing.fetch_add(1);
            break;
          }
        }
      });
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  while (std::chrono::steady_clock::now() < deadline && (parsed < count || pressing == 0)) {
    std::this_thread::sleep_for(5ms);
  }
  std::printf(
      "netns_peer contacts: %d ContactSet samples parsed on %s, %d with a pressing contact, "
      "%d unparsable\n",
      parsed.load(), topic.c_str(), pressing.load(), unparsable.load());
  return parsed >= count && pressing > 0 && unparsable == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: netns_peer pub|sub|contacts TOPIC COUNT [DOMAIN]\n");
    return 2;
  }
  try {
    const std::string mode = argv[1];
    const std::string topic = argv[2];
    const int count = std::atoi(argv[3]);
    vtp::dds::ParticipantOptions options;
    options.transport = vtp::dds::Transport::kUdp;
    options.domain_id = argc > 4 ? std::atoi(argv[4]) : -1;
    options.name = "netns_peer_" + mode;
    vtp::dds::Participant participant(options);
    if (mode == "pub") return Publish(participant, topic, count);
    if (mode == "sub") return Subscribe(participant, topic, count);
    if (mode == "contacts") return SubscribeContacts(participant, topic, count);
    std::fprintf(stderr, "netns_peer: unknown mode '%s' (pub, sub or contacts)\n", mode.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netns_peer: %s\n", e.what());
    return 1;
  }
}
