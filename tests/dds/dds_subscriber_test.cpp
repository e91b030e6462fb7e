// The process-wide participant cache and the typed Subscriber<M> API, with real Fast DDS
// participants (intraprocess delivery off, so samples cross shared memory or UDP).

#include <mutex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dds/bytes_writer.h"
#include "dds/participant_cache.h"
#include "dds/subscriber.h"
#include "pipeline/config_error.h"
#include "tests/dds/dds_test_util.h"
#include "vtp/header.pb.h"

namespace vtp::dds {
namespace {

using testing::TestDomain;
using testing::UniqueTopic;
using testing::WaitUntil;
using namespace std::chrono_literals;

class NoIntraprocess : public ::testing::Environment {
 public:
  void SetUp() override { SetIntraprocessDelivery(false); }
};
[[maybe_unused]] const auto* const kEnvironment =
    ::testing::AddGlobalTestEnvironment(new NoIntraprocess);

TEST(DdsParticipantCache, OneParticipantPerDomainAndTransportReferenceCounted) {
  const int domain = TestDomain();
  ASSERT_EQ(SharedParticipantCount(), 0);
  {
    std::vector<std::shared_ptr<Participant>> ten;
    for (int i = 0; i < 10; ++i)
      ten.push_back(SharedParticipant({.domain_id = domain, .transport = Transport::kShm}));
    for (const auto& p : ten) EXPECT_EQ(p.get(), ten.front().get());
    EXPECT_EQ(SharedParticipantCount(), 1);
    EXPECT_EQ(ten.front()->domain_id(), domain);

    auto udp = SharedParticipant({.domain_id = domain, .transport = Transport::kUdp});
    auto other_domain =
        SharedParticipant({.domain_id = (domain + 1) % 230, .transport = Transport::kShm});
    EXPECT_NE(udp.get(), ten.front().get());
    EXPECT_NE(other_domain.get(), ten.front().get());
    EXPECT_EQ(SharedParticipantCount(), 3);
    ten.resize(1);
    EXPECT_EQ(SharedParticipantCount(), 3);  // one user left keeps it alive
  }
  EXPECT_EQ(SharedParticipantCount(), 0);  // the last release destroys it
  // A new one after that is a fresh participant that works.
  auto again = SharedParticipant({.domain_id = domain, .transport = Transport::kShm});
  EXPECT_NE(again->native(), nullptr);
}

TEST(DdsParticipantCache, BadDomainIsAConfigErrorAndCachesNothing) {
  EXPECT_THROW(SharedParticipant({.domain_id = 999}), ConfigError);
  EXPECT_EQ(SharedParticipantCount(), 0);
}

class HeaderCollector {
 public:
  void Add(const v1::Header& h) {
    std::lock_guard lock(mutex_);
    headers_.push_back(h);
  }
  std::vector<v1::Header> headers() const {
    std::lock_guard lock(mutex_);
    return headers_;
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return headers_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::vector<v1::Header> headers_;
};

TEST(DdsSubscriber, TypeNameComesFromTheDescriptor) {
  EXPECT_EQ(Subscriber<v1::Header>::dds_type_name(), "vtp::Header");
  EXPECT_EQ(DdsTypeNameOf<v1::Header>(), "vtp::Header");
}

void PublishAndReceive(Transport transport) {
  const std::string topic =
      UniqueTopic(std::string("headers_") + std::string(TransportName(transport)));
  HeaderCollector got;
  // Writer and reader in separate participants (different names, same domain): the
  // subscriber uses the shared one, the writer a participant of its own.
  Participant writer_participant(
      {.domain_id = TestDomain(), .transport = transport, .name = "test_writer"});
  BytesWriter writer(writer_participant, topic, "vtp::Header", QosProfileByName("state", 64));
  Subscriber<v1::Header> subscriber(
      topic,
      [&](const v1::Header& h, const SampleMeta& meta) {
        EXPECT_GT(meta.sequence_number, 0u);
        got.Add(h);
      },
      {.domain_id = TestDomain(), .transport = transport, .qos = "state", .depth = 64});
  ASSERT_TRUE(writer.WaitForReaders(1, testing::kDiscoveryTimeout));
  ASSERT_TRUE(subscriber.WaitForWriters(1, testing::kDiscoveryTimeout));

  constexpr int kCount = 20;
  std::string bytes;
  for (int i = 0; i < kCount; ++i) {
    v1::Header h;
    h.set_seq(static_cast<std::uint64_t>(i));
    h.set_stamp_ns(1000 + i);
    h.set_origin_ns(900 + i);
    h.set_frame_id("left_sensor");
    h.set_source("sim.frames");
    ASSERT_TRUE(h.SerializeToString(&bytes));
    ASSERT_TRUE(writer.Write({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}));
  }
  // Garbage under the right type name: field 31 with wire type 7 never parses.
  const std::vector<std::uint8_t> garbage = {0xFF, 0xFF, 0xFF, 0xFF, 0x0F};
  ASSERT_TRUE(writer.Write(garbage));
  ASSERT_TRUE(WaitUntil([&] { return got.size() == kCount && subscriber.undecodable() == 1; }))
      << got.size() << " samples, " << subscriber.undecodable() << " undecodable";
  const auto headers = got.headers();
  for (int i = 0; i < kCount; ++i) {
    EXPECT_EQ(headers[i].seq(), static_cast<std::uint64_t>(i));
    EXPECT_EQ(headers[i].stamp_ns(), 1000 + i);
    EXPECT_EQ(headers[i].origin_ns(), 900 + i);
    EXPECT_EQ(headers[i].frame_id(), "left_sensor");
    EXPECT_EQ(headers[i].source(), "sim.frames");
  }
  EXPECT_EQ(subscriber.received(), static_cast<std::uint64_t>(kCount));
  EXPECT_EQ(subscriber.callback_errors(), 0u);
}

TEST(DdsSubscriber, ReceivesTypedSamplesOverSharedMemoryAndCountsGarbage) {
  PublishAndReceive(Transport::kShm);
}

TEST(DdsSubscriber, ReceivesTypedSamplesOverUdpAndCountsGarbage) {
  PublishAndReceive(Transport::kUdp);
}

TEST(DdsSubscriber, OnlyWritersOfTheSameTypeMatch) {
  const std::string topic = UniqueTopic("mismatch");
  Participant writer_participant(
      {.domain_id = TestDomain(), .transport = Transport::kShm, .name = "test_writer"});
  BytesWriter other(writer_participant, topic, "vtp::ContactSet", QosProfileByName("sensor", 4));
  Subscriber<v1::Header> subscriber(topic, [](const v1::Header&, const SampleMeta&) {},
                                    {.domain_id = TestDomain(), .transport = Transport::kShm});
  // Discovery has time to see the writer; it never matches a reader of another type.
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(subscriber.matched_writers(), 0);
  EXPECT_EQ(other.matched_readers(), 0);
}

TEST(DdsSubscriber, BadOptionsAreConfigErrors) {
  auto make = [](const SubscriberOptions& options) {
    Subscriber<v1::Header> s(
        UniqueTopic("bad"), [](const v1::Header&, const SampleMeta&) {}, options);
  };
  EXPECT_THROW(make({.domain_id = TestDomain(), .qos = "fast"}), ConfigError);
  EXPECT_THROW(make({.domain_id = TestDomain(), .depth = 0}), ConfigError);
  EXPECT_THROW(make({.domain_id = 500}), ConfigError);
}

}  // namespace
}  // namespace vtp::dds
