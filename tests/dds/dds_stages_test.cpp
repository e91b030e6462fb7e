// DdsPublish and DdsSubscribe with real Fast DDS participants: every schema type from one
// process to another over shared memory and over UDP, transient-local state for a late
// joiner, exact decimation, undecodable samples counted, one participant per process,
// and the configuration errors. In-process tests turn intraprocess delivery off and give
// the publisher and subscriber different transports (so different participants): every
// sample crosses a real transport.

#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dds/bytes_reader.h"
#include "dds/bytes_writer.h"
#include "dds/participant_cache.h"
#include "dds/topic_discovery.h"
#include "pipeline/clock.h"
#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/builtin_catalog.h"
#include "stages/dds/dds_publish.h"
#include "stages/dds/dds_subscribe.h"
#include "stages/dds/ros2_publisher.h"
#include "tests/dds/dds_stage_rigs.h"
#include "tests/dds/dds_test_util.h"
#include "tests/dds/wire_test_rig.h"
#include "vtp/tactile.pb.h"

namespace vtp::io {
namespace {

using dds::testing::kDiscoveryTimeout;
using dds::testing::TestDomain;
using dds::testing::UniqueTopic;
using dds::testing::WaitUntil;
using ::testing::HasSubstr;
using testing::PublishParams;
using testing::PublishRig;
using testing::SamePayload;
using testing::SampleBytes;
using testing::SubscribeParams;
using testing::SubscribeRig;
using testing::WireCollector;
using testing::WireFeeder;

class NoIntraprocess : public ::testing::Environment {
 public:
  void SetUp() override { dds::SetIntraprocessDelivery(false); }
};
[[maybe_unused]] const auto* const kEnvironment =
    ::testing::AddGlobalTestEnvironment(new NoIntraprocess);

std::int64_t SystemUtcNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// What a sample looks like after one trip through the in-process types (the converter
/// may normalise), which is what must arrive on the other side.
std::string Canonical(const WireType& wire, const std::string& bytes) {
  SimulatedClock clock;
  WireFeeder feeder(wire);
  WireCollector collector(wire);
  feeder.set_name("f");
  collector.set_name("c");
  feeder.set_clock(&clock);
  collector.set_clock(&clock);
  auto edge = ConnectPorts(feeder.out(), collector.in(), 4, Overflow::kDropNewest);
  feeder.Emit(bytes);
  collector.Collect();
  return collector.received().empty() ? std::string() : collector.received().front();
}

// ------------------------------------------------------------------ two processes

TEST(DdsStagesRig, EveryWireTypeHasASampleWithItsFieldsSet) {
  for (const WireType* wire : AllWireTypes()) {
    int level = -1;
    const std::string bytes = SampleBytes(*wire, 2, &level);
    EXPECT_FALSE(bytes.empty()) << wire->type_name();
    EXPECT_GE(level, 1) << wire->type_name() << ": only the header survives its converter";
    std::printf("%-18s sample fill level %d, %zu bytes\n", std::string(wire->type_name()).c_str(),
                level, bytes.size());
  }
}

constexpr int kSamplesPerType = 5;

std::string TypeTopic(int parent_pid, const WireType& wire, const std::string& transport) {
  return "vtp_test/" + std::to_string(parent_pid) + "/" + transport + "/" +
         std::string(wire.type_name());
}

int ThreadsOfThisProcess() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Threads:", 0) == 0) return std::stoi(line.substr(8));
  }
  return -1;
}

/// The child: one DdsPublish per wire type, each waits for its reader, sends
/// kSamplesPerType samples and the acknowledgments, then the child waits for the parent
/// to close `done_fd`. Exit code 0, or 10 + the index of the type that failed.
[[noreturn]] void PublishEveryTypeChild(int parent_pid, const std::string& transport, int done_fd) {
  int code = 0;
  {
    std::vector<std::unique_ptr<PublishRig>> rigs;
    const auto& types = AllWireTypes();
    for (const WireType* wire : types) {
      DdsPublishParams p = PublishParams(std::string(wire->type_name()),
                                         TypeTopic(parent_pid, *wire, transport), transport);
      p.domain_id = TestDomain(parent_pid);
      rigs.push_back(std::make_unique<PublishRig>(*wire, p));
      rigs.back()->publish.Start();
    }
    for (std::size_t t = 0; t < types.size() && code == 0; ++t) {
      PublishRig& rig = *rigs[t];
      const char* failure = nullptr;
      if (!WaitUntil([&] { return rig.publish.matched_readers() >= 1; })) failure = "no reader";
      for (int i = 0; i < kSamplesPerType && failure == nullptr; ++i) {
        if (!rig.Send(SampleBytes(*types[t], i))) failure = "sample rejected";
      }
      rig.publish.Stop();  // reliable: waits for the acknowledgments
      if (failure == nullptr && rig.publish.published() != kSamplesPerType) failure = "not written";
      if (failure != nullptr) {
        std::fprintf(stderr, "publisher child: %s: %s\n", rig.publish.name().c_str(), failure);
        code = 10 + static_cast<int>(t);
      }
    }
    pollfd wait_done{done_fd, POLLIN, 0};
    if (code == 0) ::poll(&wait_done, 1, 60000);  // EOF when the parent is done
  }
  ::_exit(code);
}

void EveryTypeBetweenProcesses(const std::string& transport) {
  if (ThreadsOfThisProcess() != 1) {
    GTEST_SKIP() << "fork needs a single-threaded process (run under ctest: one test a process)";
  }
  const int parent_pid = ::getpid();
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_fds[1]);
    PublishEveryTypeChild(parent_pid, transport, pipe_fds[0]);
  }
  ::close(pipe_fds[0]);

  const auto& types = AllWireTypes();
  ASSERT_GE(types.size(), 9u);
  std::vector<std::unique_ptr<SubscribeRig>> rigs;
  for (const WireType* wire : types) {
    rigs.push_back(std::make_unique<SubscribeRig>(
        *wire, SubscribeParams(std::string(wire->type_name()),
                               TypeTopic(parent_pid, *wire, transport), transport)));
    rigs.back()->subscribe.Start();
  }
  int status = -1;
  bool exited = false;
  auto child_exited = [&] {
    if (!exited) exited = ::waitpid(child, &status, WNOHANG) == child;
    return exited;
  };
  for (std::size_t t = 0; t < types.size(); ++t) {
    const WireType& wire = *types[t];
    SubscribeRig& rig = *rigs[t];
    EXPECT_TRUE(rig.WaitFor(kSamplesPerType, child_exited))
        << wire.type_name() << ": " << rig.collector.received().size() << " of " << kSamplesPerType
        << " samples over " << transport;
    const auto& got = rig.collector.received();
    ASSERT_LE(got.size(), static_cast<std::size_t>(kSamplesPerType));
    int level = -1;
    SampleBytes(wire, 0, &level);
    for (std::size_t i = 0; i < got.size(); ++i) {
      const std::string expected = Canonical(wire, SampleBytes(wire, static_cast<int>(i)));
      EXPECT_TRUE(SamePayload(wire, got[i], expected))
          << wire.type_name() << " sample " << i << " (fill level " << level << ") differs";
      EXPECT_EQ(rig.collector.envelopes()[i].origin_ns, 1000 + static_cast<std::int64_t>(i));
    }
    EXPECT_EQ(rig.subscribe.metrics().bad_inputs.Get(), 0u) << wire.type_name();
    EXPECT_EQ(rig.subscribe.dds_type_name(), wire.dds_type_name());
  }
  ::close(pipe_fds[1]);
  if (!exited) {
    ASSERT_EQ(::waitpid(child, &status, 0), child);
  }
  ASSERT_TRUE(WIFEXITED(status));
  const int code = WEXITSTATUS(status);
  EXPECT_EQ(code, 0) << "publisher child failed on type "
                     << (code >= 10 && code - 10 < static_cast<int>(types.size())
                             ? std::string(types[code - 10]->type_name())
                             : std::to_string(code));
}

TEST(DdsStagesTwoProcess, EveryTypeOverSharedMemory) { EveryTypeBetweenProcesses("shm"); }
TEST(DdsStagesTwoProcess, EveryTypeOverUdp) { EveryTypeBetweenProcesses("udp"); }

// ------------------------------------------------------------------ one process

const WireType& ContactSetWire() {
  const WireType* wire = FindWireType("ContactSet");
  EXPECT_NE(wire, nullptr);
  return *wire;
}

TEST(DdsStages, LateJoiningStateSubscriberGetsTheWritersHistory) {
  const WireType& wire = ContactSetWire();
  const std::string topic = UniqueTopic("late_join");
  PublishRig pub(wire, PublishParams("ContactSet", topic, "udp", "state", 10));
  pub.publish.Start();
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(pub.Send(SampleBytes(wire, i)));
  ASSERT_EQ(pub.publish.published(), 5u);
  ASSERT_EQ(pub.publish.matched_readers(), 0);  // nobody heard them live

  SubscribeRig late(wire, SubscribeParams("ContactSet", topic, "both", "state", 10));
  SubscribeRig late_volatile(wire, SubscribeParams("ContactSet", topic, "both", "sensor", 10));
  late.subscribe.Start();
  late_volatile.subscribe.Start();
  ASSERT_TRUE(late.WaitFor(5)) << late.collector.received().size() << " of 5";
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(
        SamePayload(wire, late.collector.received()[i], Canonical(wire, SampleBytes(wire, i))));
    EXPECT_EQ(late.collector.envelopes()[i].origin_ns, 1000 + i);
  }
  // A volatile (sensor) reader matched too, but it gets no history: only what is sent next.
  ASSERT_TRUE(WaitUntil([&] { return late_volatile.subscribe.matched_writers() == 1; }));
  ASSERT_TRUE(pub.Send(SampleBytes(wire, 5)));
  ASSERT_TRUE(late_volatile.WaitFor(1));
  ASSERT_TRUE(late.WaitFor(6));
  late_volatile.Poll();
  ASSERT_EQ(late_volatile.collector.received().size(), 1u);
  EXPECT_EQ(late_volatile.collector.envelopes()[0].origin_ns, 1005);
}

TEST(DdsStages, DecimationPublishesExactlyEveryNth) {
  const WireType& wire = ContactSetWire();
  const std::string topic = UniqueTopic("decimation");
  DdsPublishParams p = PublishParams("ContactSet", topic, "udp", "state", 200);
  p.decimation = 7;
  PublishRig pub(wire, p);
  SubscribeRig sub(wire, SubscribeParams("ContactSet", topic, "both", "state", 200));
  pub.publish.Start();
  sub.subscribe.Start();
  ASSERT_TRUE(WaitUntil([&] { return pub.publish.matched_readers() == 1; }));
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(pub.Send(SampleBytes(wire, i)));
  pub.publish.Stop();                       // all acknowledged
  EXPECT_EQ(pub.publish.published(), 15u);  // 0, 7, ..., 98
  EXPECT_EQ(pub.publish.decimated(), 85u);
  ASSERT_TRUE(sub.WaitFor(15));
  sub.Poll();
  ASSERT_EQ(sub.collector.received().size(), 15u);
  for (int k = 0; k < 15; ++k) {
    EXPECT_EQ(sub.collector.envelopes()[k].origin_ns, 1000 + 7 * k);
    EXPECT_TRUE(
        SamePayload(wire, sub.collector.received()[k], Canonical(wire, SampleBytes(wire, 7 * k))));
  }
}

// Under the real-time clock the header that leaves is in UTC (graph time + the clock's
// offset, read here by a plain reader as protobuf), and a real-time subscriber maps it
// back onto its own graph clock: the origin arrives as it was sent.
TEST(DdsStages, RealTimeStampsLeaveInUtcAndComeBackOnTheGraphClock) {
  const WireType& wire = ContactSetWire();
  const std::string topic = UniqueTopic("utc");
  SteadyClock steady;
  ASSERT_GT(steady.utc_offset_ns(), 0);
  PublishRig pub(wire, PublishParams("ContactSet", topic, "udp", "state", 16), &steady);
  SubscribeRig sub(wire, SubscribeParams("ContactSet", topic, "both", "state", 16), &steady);
  std::mutex mutex;
  std::vector<v1::ContactSet> raw;
  dds::Participant plain({.domain_id = TestDomain(), .transport = dds::Transport::kUdp});
  dds::BytesReader reader(plain, topic, wire.dds_type_name(), dds::QosProfileByName("state", 16),
                          [&](std::span<const std::uint8_t> bytes, const dds::SampleMeta&) {
                            v1::ContactSet m;
                            if (!m.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())))
                              return;
                            std::lock_guard lock(mutex);
                            raw.push_back(m);
                          });
  pub.publish.Start();
  sub.subscribe.Start();
  ASSERT_TRUE(WaitUntil([&] { return pub.publish.matched_readers() == 2; }));
  const std::int64_t sent_from_utc_ns = SystemUtcNs();
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(pub.Send(SampleBytes(wire, i)));
  const std::int64_t sent_until_utc_ns = SystemUtcNs();
  ASSERT_TRUE(sub.WaitFor(5));
  ASSERT_TRUE(WaitUntil([&] {
    std::lock_guard lock(mutex);
    return raw.size() == 5;
  }));
  for (int i = 0; i < 5; ++i) {
    const v1::Header& h = raw[i].header();
    // Within 1 ms of the system clock around the sends (the offset is measured once).
    EXPECT_GE(h.stamp_ns(), sent_from_utc_ns - 1'000'000) << i;
    EXPECT_LE(h.stamp_ns(), sent_until_utc_ns + 1'000'000) << i;
    EXPECT_EQ(h.origin_ns(), 1000 + i + steady.utc_offset_ns()) << i;
    EXPECT_EQ(sub.collector.envelopes()[i].origin_ns, 1000 + i) << i;  // back on graph time
  }
}

TEST(DdsStages, UndecodableSamplesAreCountedAndNothingIsEmitted) {
  const WireType& wire = ContactSetWire();
  const std::string topic = UniqueTopic("garbage");
  dds::Participant other({.domain_id = TestDomain(), .transport = dds::Transport::kShm});
  dds::BytesWriter writer(other, topic, wire.dds_type_name(), dds::QosProfileByName("state", 64));
  SubscribeRig sub(wire, SubscribeParams("ContactSet", topic, "shm", "state", 64));
  sub.subscribe.Start();
  ASSERT_TRUE(writer.WaitForReaders(1, kDiscoveryTimeout));
  // Field 31 with wire type 7 and a truncated varint: never a valid protobuf message.
  const std::vector<std::vector<std::uint8_t>> garbage = {
      {0xFF, 0xFF, 0xFF}, {0x08, 0x80}, {0x1A, 0x7F, 0x01}, {0xFF}, {0x0A, 0x05, 0x01}};
  for (const auto& g : garbage) ASSERT_TRUE(writer.Write(g));
  ASSERT_TRUE(WaitUntil([&] {
    sub.Poll();
    return sub.subscribe.metrics().bad_inputs.Get() == garbage.size();
  })) << sub.subscribe.metrics().bad_inputs.Get();
  EXPECT_TRUE(sub.collector.received().empty());
  EXPECT_EQ(sub.subscribe.emitted(), 0u);
  // A good sample after the bad ones still gets through.
  const std::string good = SampleBytes(wire, 3);
  ASSERT_TRUE(writer.Write({reinterpret_cast<const std::uint8_t*>(good.data()), good.size()}));
  ASSERT_TRUE(sub.WaitFor(1));
  EXPECT_TRUE(SamePayload(wire, sub.collector.received()[0], Canonical(wire, good)));
  EXPECT_EQ(sub.subscribe.metrics().bad_inputs.Get(), garbage.size());
}

TEST(DdsStages, AllStagesOfAProcessShareOneParticipant) {
  const WireType& wire = ContactSetWire();
  std::vector<std::unique_ptr<DdsPublish>> publishers;
  for (int i = 0; i < 10; ++i) {
    publishers.push_back(std::make_unique<DdsPublish>(
        PublishParams("ContactSet", UniqueTopic("share" + std::to_string(i)), "shm")));
    publishers.back()->set_name("p" + std::to_string(i));
    publishers.back()->Start();
  }
  SubscribeRig sub(wire, SubscribeParams("ContactSet", UniqueTopic("share0"), "shm"));
  sub.subscribe.Start();
  EXPECT_EQ(dds::SharedParticipantCount(), 1);
  publishers.clear();
  sub.subscribe.Stop();
  EXPECT_EQ(dds::SharedParticipantCount(), 0);
}

TEST(DdsStages, DiscoveryListsPublishedTopicsWithTheirTypes) {
  const std::string topic = UniqueTopic("discovered");
  DdsPublish contacts(PublishParams("ContactSet", topic, "shm"));
  contacts.set_name("contacts");
  DdsPublishParams ros2 = PublishParams("Twist", topic + "_twist", "shm", "sensor", 4);
  ros2.ros2 = true;
  DdsPublish twist(ros2);
  twist.set_name("twist");
  dds::TopicDiscovery discovery({.domain_id = TestDomain(), .transport = dds::Transport::kShm});
  contacts.Start();
  twist.Start();
  EXPECT_EQ(twist.dds_type_name(), "geometry_msgs::msg::dds_::TwistStamped_");
  EXPECT_EQ(discovery.WaitForWriterType(topic, kDiscoveryTimeout), "vtp::ContactSet");
  EXPECT_EQ(discovery.WaitForWriterType("rt/" + topic + "_twist", kDiscoveryTimeout),
            "geometry_msgs::msg::dds_::TwistStamped_");
  bool listed = false;
  for (const dds::DiscoveredTopic& t : discovery.Topics()) {
    if (t.topic == topic) {
      listed = true;
      EXPECT_EQ(t.type, "vtp::ContactSet");
      EXPECT_EQ(t.writers, 1);
    }
  }
  EXPECT_TRUE(listed);
}

// ------------------------------------------------------------------ configuration

template <class P>
std::string ErrorOf(const P& p, std::string* field = nullptr) {
  try {
    ValidateParams(p);
  } catch (const ConfigError& e) {
    if (field) *field = e.field();
    return e.what();
  }
  return "";
}

TEST(DdsStagesConfig, PublishErrorsNameTheFieldAndTheRule) {
  DdsPublishParams good = PublishParams("ContactSet", "vtp/x", "shm");
  EXPECT_EQ(ErrorOf(good), "");
  std::string field;
  DdsPublishParams p = good;
  p.type = "Banana";
  EXPECT_THAT(ErrorOf(p, &field), HasSubstr(WireTypeNames()));
  EXPECT_EQ(field, "type");
  p = good;
  p.topic = "";
  EXPECT_NE(ErrorOf(p, &field), "");
  EXPECT_EQ(field, "topic");
  p = good;
  p.qos = "fast";
  EXPECT_THAT(ErrorOf(p, &field), HasSubstr("sensor, command, state"));
  EXPECT_EQ(field, "qos");
  p = good;
  p.depth = 0;
  EXPECT_NE(ErrorOf(p, &field), "");
  EXPECT_EQ(field, "depth");
  p = good;
  p.transport = "carrier_pigeon";
  EXPECT_THAT(ErrorOf(p, &field), HasSubstr("shm, udp, both"));
  EXPECT_EQ(field, "transport");
  p = good;
  p.domain_id = 233;
  EXPECT_NE(ErrorOf(p, &field), "");
  EXPECT_EQ(field, "domain_id");
  p = good;
  p.decimation = 0;
  EXPECT_THAT(ErrorOf(p, &field), HasSubstr("decimation = 0: must be >= 1"));
  EXPECT_EQ(field, "decimation");
  p = good;
  p.ros2 = true;
  p.type = "TactileFrame";
  EXPECT_THAT(ErrorOf(p, &field), HasSubstr(Ros2MappableTypes()));
  EXPECT_EQ(field, "ros2");
  p.type = "Twist";
  EXPECT_EQ(ErrorOf(p), "");
}

TEST(DdsStagesConfig, SubscribeErrorsNameTheFieldAndTheRule) {
  DdsSubscribeParams good = SubscribeParams("TactileFrame", "vtp/raw", "udp");
  EXPECT_EQ(ErrorOf(good), "");
  std::string field;
  DdsSubscribeParams p = good;
  p.type = "Banana";
  EXPECT_THAT(ErrorOf(p, &field), HasSubstr(WireTypeNames()));
  EXPECT_EQ(field, "type");
  p = good;
  p.poll_period_ms = 0;
  EXPECT_THAT(ErrorOf(p, &field), HasSubstr("poll_period_ms = 0: must be finite and > 0 ms"));
  EXPECT_EQ(field, "poll_period_ms");
  p.poll_period_ms = 60001;
  EXPECT_THAT(ErrorOf(p, &field),
              HasSubstr("poll_period_ms = 60001: must be finite and <= 60000 ms"));
  EXPECT_EQ(field, "poll_period_ms");
  p = good;
  p.backlog = 0;
  EXPECT_THAT(ErrorOf(p, &field), HasSubstr("backlog = 0: must be in [1, 1000000]"));
  EXPECT_EQ(field, "backlog");
  p = good;
  p.qos = "x";
  EXPECT_NE(ErrorOf(p, &field), "");
  EXPECT_EQ(field, "qos");
}

TEST(DdsStagesConfig, CatalogKnowsBothKindsWithTypedPortsAndRejectsAnEmptyTopic) {
  const Catalog& catalog = BuiltinCatalog();
  const KindInfo* publish = catalog.Find("DdsPublish");
  const KindInfo* subscribe = catalog.Find("DdsSubscribe");
  ASSERT_NE(publish, nullptr);
  ASSERT_NE(subscribe, nullptr);
  EXPECT_FALSE(publish->is_source);
  EXPECT_TRUE(subscribe->is_source);
  ASSERT_EQ(publish->ports.size(), 1u);
  EXPECT_EQ(publish->ports[0].name, "in");
  EXPECT_EQ(publish->ports[0].type, "ContactSet");
  ASSERT_EQ(subscribe->ports.size(), 1u);
  EXPECT_EQ(subscribe->ports[0].name, "out");

  std::vector<ParamProblem> problems;
  EXPECT_EQ(publish->make(YAML::Load("{topic: '', type: Twist}"), problems), nullptr);
  ASSERT_FALSE(problems.empty());
  EXPECT_THAT(problems.front().message, HasSubstr("topic"));
  problems.clear();
  EXPECT_EQ(subscribe->make(YAML::Load("{topic: vtp/raw, type: Banana}"), problems), nullptr);
  ASSERT_FALSE(problems.empty());
  EXPECT_THAT(problems.front().message, HasSubstr(WireTypeNames()));
  problems.clear();
  std::unique_ptr<Stage> made =
      subscribe->make(YAML::Load("{topic: vtp/raw, type: TactileFrame}"), problems);
  ASSERT_NE(made, nullptr);
  EXPECT_EQ(made->outputs().front()->type_name(), "TactileFrame");
  EXPECT_EQ(made->period_ns(), 1'000'000);
}

}  // namespace
}  // namespace vtp::io
