// vtp::dds against real Fast DDS participants in one process (no mocks): the wire layout
// of OctetTopicType, malformed payloads, QoS profiles, and publish/subscribe over shm,
// udp and both. Intraprocess delivery is off so that samples really cross a transport.

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "dds/bytes_reader.h"
#include "dds/bytes_writer.h"
#include "dds/octet_topic_type.h"
#include "dds/participant.h"
#include "dds/qos_profile.h"
#include "pipeline/config_error.h"

#if defined(__SANITIZE_ADDRESS__)
// Fast DDS 2.9 deletes its statistics writer through the wrong type (a library bug, seen
// in ~RTPSWriter); without this every DDS test aborts under VTP_SANITIZE=address.
extern "C" const char* __asan_default_options() { return "new_delete_type_mismatch=0"; }
#endif

namespace vtp::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using Bytes = std::vector<std::uint8_t>;
using namespace std::chrono_literals;

// Generous: it only bounds a failure, and ASan runs beside other tests on two cores.
constexpr auto kTimeout = 15000ms;
constexpr const char* kType = "vtp::TestBytes";

class NoIntraprocess : public ::testing::Environment {
 public:
  void SetUp() override { SetIntraprocessDelivery(false); }
};
[[maybe_unused]] const auto* const kEnvironment =
    ::testing::AddGlobalTestEnvironment(new NoIntraprocess);

// A domain of its own per process, so that parallel test processes do not meet.
int TestDomain() { return static_cast<int>(::getpid() % 200); }

std::string UniqueTopic(const std::string& name) {
  return "vtp_test/" + std::to_string(::getpid()) + "/" + name;
}

// Polls `done` until it holds or kTimeout passes.
bool WaitUntil(const std::function<bool()>& done) {
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(2ms);
  }
  return true;
}

Bytes Pattern(std::size_t size) {
  Bytes bytes(size);
  for (std::size_t i = 0; i < size; ++i) bytes[i] = static_cast<std::uint8_t>(i * 31 + 7);
  return bytes;
}

// Thread-safe sink for a BytesReader callback.
class Collector {
 public:
  struct Sample {
    Bytes bytes;
    SampleMeta meta;
  };

  BytesCallback Callback() {
    return [this](std::span<const std::uint8_t> bytes, const SampleMeta& meta) {
      std::lock_guard<std::mutex> lock(mutex_);
      samples_.push_back({Bytes(bytes.begin(), bytes.end()), meta});
    };
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_.size();
  }
  std::vector<Sample> samples() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Sample> samples_;
};

ParticipantOptions Options(Transport transport, const std::string& name) {
  ParticipantOptions options;
  options.domain_id = TestDomain();
  options.transport = transport;
  options.name = name;
  return options;
}

Bytes Serialize(OctetTopicType& type, const Bytes& bytes) {
  OctetSample sample{bytes};
  SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return Bytes(payload.data, payload.data + payload.length);
}

// Runs deserialize on raw payload bytes; `sample` receives the result.
bool Deserialize(OctetTopicType& type, const Bytes& raw, OctetSample* sample) {
  SerializedPayload_t payload(static_cast<std::uint32_t>(std::max<std::size_t>(raw.size(), 1)));
  std::copy(raw.begin(), raw.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(raw.size());
  return type.deserialize(&payload, sample);
}

// ---------------------------------------------------------------- wire layout

TEST(DdsOctetTopicType, SerializesAsLittleEndianCdrSequenceOfOctets) {
  OctetTopicType type(kType);
  // Encapsulation CDR_LE (00 01), options (00 00), uint32 length 3 (LE), the octets.
  EXPECT_EQ(Serialize(type, {0xDE, 0xAD, 0xBE}),
            (Bytes{0x00, 0x01, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00, 0xDE, 0xAD, 0xBE}));
  EXPECT_EQ(Serialize(type, {}), (Bytes{0x00, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}));
  const Bytes big = Pattern(300);
  Bytes expected = {0x00, 0x01, 0x00, 0x00, 0x2C, 0x01, 0x00, 0x00};  // 300 = 0x012C
  expected.insert(expected.end(), big.begin(), big.end());
  EXPECT_EQ(Serialize(type, big), expected);
}

// Writes `bytes` through the encoder interface, as DdsPublish does with protobuf.
class CopyEncoder final : public OctetEncoder {
 public:
  explicit CopyEncoder(const Bytes& bytes) : bytes_(bytes) {}
  std::size_t size() const override { return bytes_.size(); }
  void EncodeTo(std::uint8_t* out) const override { std::copy(bytes_.begin(), bytes_.end(), out); }

 private:
  const Bytes& bytes_;
};

Bytes SerializeWith(OctetTopicType& type, OctetSample sample) {
  SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return Bytes(payload.data, payload.data + payload.length);
}

TEST(DdsOctetTopicType, ViewAndEncoderWriteTheSameWireBytesAsOwnedBytes) {
  OctetTopicType type(kType, 1000);
  for (const Bytes& bytes : {Bytes{}, Bytes{0xDE, 0xAD, 0xBE}, Pattern(300)}) {
    const Bytes expected = Serialize(type, bytes);
    OctetSample viewed;
    viewed.bytes = {9, 9, 9};  // ignored: the view wins
    viewed.view = bytes.empty() ? std::span<const std::uint8_t>(expected.data(), 0)
                                : std::span<const std::uint8_t>(bytes);
    EXPECT_EQ(SerializeWith(type, viewed), expected);
    const CopyEncoder encoder(bytes);
    OctetSample encoded;
    encoded.view = viewed.view;  // ignored: the encoder wins
    encoded.encoder = &encoder;
    EXPECT_EQ(SerializeWith(type, encoded), expected);
    OctetSample read;
    ASSERT_TRUE(Deserialize(type, SerializeWith(type, encoded), &read));
    EXPECT_EQ(read.bytes, bytes);
  }
  // The limit holds for an encoder too.
  const Bytes big = Pattern(1001);
  const CopyEncoder too_big(big);
  OctetSample sample;
  sample.encoder = &too_big;
  SerializedPayload_t payload(2000);
  EXPECT_FALSE(type.serialize(&sample, &payload));
}

TEST(DdsOctetTopicType, NameSizeAndKeylessness) {
  OctetTopicType type("vtp::ContactSet", 1000);
  EXPECT_STREQ(type.getName(), "vtp::ContactSet");
  EXPECT_EQ(type.m_typeSize, 1008u);
  EXPECT_FALSE(type.m_isGetKeyDefined);
  EXPECT_FALSE(type.is_bounded());
  EXPECT_FALSE(type.is_plain());
  EXPECT_EQ(OctetTopicType(kType).m_typeSize, 8u + (16u << 20));
  EXPECT_THROW(OctetTopicType(kType, 0), ConfigError);
  EXPECT_THROW(OctetTopicType("", 10), ConfigError);
}

TEST(DdsOctetTopicType, DeserializesBothByteOrders) {
  OctetTopicType type(kType);
  OctetSample sample;
  ASSERT_TRUE(
      Deserialize(type, {0x00, 0x01, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x0A, 0x0B}, &sample));
  EXPECT_EQ(sample.bytes, (Bytes{0x0A, 0x0B}));
  EXPECT_TRUE(sample.valid);
  // Big-endian CDR from another vendor; trailing padding is ignored.
  ASSERT_TRUE(Deserialize(
      type, {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x03, 0x01, 0x02, 0x03, 0x00}, &sample));
  EXPECT_EQ(sample.bytes, (Bytes{0x01, 0x02, 0x03}));
  const Bytes big = Pattern(100 * 1024);
  ASSERT_TRUE(Deserialize(type, Serialize(type, big), &sample));
  EXPECT_EQ(sample.bytes, big);
}

TEST(DdsOctetTopicType, RejectsMalformedPayloadsWithoutCrashing) {
  OctetTopicType type(kType, 64);
  const std::vector<Bytes> malformed = {
      {},                                                         // nothing
      {0x00, 0x01, 0x00},                                         // short header
      {0x00, 0x01, 0x00, 0x00, 0x01, 0x00},                       // short length
      {0x00, 0x01, 0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 1},        // length 4, one octet
      {0x00, 0x01, 0x00, 0x00, 0xFF, 0xFF, 0xFF, 0xFF, 1, 2, 3},  // length 2^32-1
      {0x00, 0x00, 0x00, 0x00, 0x10, 0x00, 0x00, 0x00, 1},        // LE length read as BE
      {0x00, 0x03, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00},           // PL_CDR_LE
      {0x01, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00},           // bad first byte
  };
  for (const Bytes& raw : malformed) {
    OctetSample sample{{9, 9}};
    EXPECT_FALSE(Deserialize(type, raw, &sample)) << ::testing::PrintToString(raw);
    EXPECT_FALSE(sample.valid);
    EXPECT_TRUE(sample.bytes.empty());
  }
  // Well formed but above max_payload_bytes.
  Bytes too_long = {0x00, 0x01, 0x00, 0x00, 65, 0x00, 0x00, 0x00};
  too_long.resize(too_long.size() + 65, 0xAA);
  OctetSample sample;
  EXPECT_FALSE(Deserialize(type, too_long, &sample));
  // A null payload pointer.
  SerializedPayload_t empty;
  EXPECT_FALSE(type.deserialize(&empty, &sample));
}

TEST(DdsOctetTopicType, RefusesToSerializeBeyondItsLimits) {
  OctetTopicType type(kType, 4);
  OctetSample sample{Bytes(5, 1)};
  SerializedPayload_t payload(64);
  EXPECT_FALSE(type.serialize(&sample, &payload));
  EXPECT_EQ(type.getSerializedSizeProvider(&sample)(), type.m_typeSize);  // clamped
  OctetSample fits{Bytes(4, 1)};
  SerializedPayload_t small(8);  // one short of 8 + 4
  EXPECT_FALSE(type.serialize(&fits, &small));
}

// ------------------------------------------------------------- configuration

TEST(DdsQosProfile, ByName) {
  const QosProfile sensor = QosProfileByName("sensor", 4);
  EXPECT_EQ(sensor.reliability, Reliability::kBestEffort);
  EXPECT_EQ(sensor.durability, Durability::kVolatile);
  EXPECT_EQ(sensor.depth, 4);
  const QosProfile state = QosProfileByName("state", 7);
  EXPECT_EQ(state.reliability, Reliability::kReliable);
  EXPECT_EQ(state.durability, Durability::kTransientLocal);

  const fdds::DataWriterQos writer = ToDataWriterQos(state);
  EXPECT_EQ(writer.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(writer.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(writer.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(writer.history().depth, 7);
  const fdds::DataReaderQos reader = ToDataReaderQos(sensor);
  EXPECT_EQ(reader.reliability().kind, fdds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(reader.durability().kind, fdds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(reader.history().depth, 4);
}

TEST(DdsQosProfile, UnknownNameThrowsConfigErrorNamingValueAndAllowed) {
  try {
    QosProfileByName("turbo", 1);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "qos");
    EXPECT_THAT(e.what(), ::testing::HasSubstr("turbo"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("sensor"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("state"));
  }
  EXPECT_THROW(QosProfileByName("sensor", 0), ConfigError);
}

TEST(DdsParticipant, TransportNames) {
  EXPECT_EQ(ParseTransport("shm"), Transport::kShm);
  EXPECT_EQ(ParseTransport("udp"), Transport::kUdp);
  EXPECT_EQ(ParseTransport("both"), Transport::kBoth);
  EXPECT_EQ(TransportName(Transport::kBoth), "both");
  try {
    ParseTransport("tcp");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "transport");
    EXPECT_THAT(e.what(), ::testing::HasSubstr("tcp"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("shm, udp, both"));
  }
}

TEST(DdsParticipant, DomainFromArgumentOrEnvironment) {
  EXPECT_EQ(ResolveDomainId(17), 17);
  EXPECT_THROW(ResolveDomainId(233), ConfigError);
  EXPECT_THROW(ResolveDomainId(-2), ConfigError);
  ::unsetenv(kDomainEnvVar);
  EXPECT_EQ(ResolveDomainId(-1), 0);
  ::setenv(kDomainEnvVar, "42", 1);
  EXPECT_EQ(ResolveDomainId(-1), 42);
  for (const char* bad : {"abc", "4x", "-1", "1000"}) {
    ::setenv(kDomainEnvVar, bad, 1);
    try {
      ResolveDomainId(-1);
      ADD_FAILURE() << bad;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), kDomainEnvVar);
      EXPECT_THAT(e.what(), ::testing::HasSubstr(bad));
    }
  }
  ::unsetenv(kDomainEnvVar);
}

TEST(DdsParticipant, QosHasExactlyTheChosenTransports) {
  namespace rtps = eprosima::fastdds::rtps;
  struct Case {
    Transport transport;
    int shm;
    int udp;
  };
  for (const Case& c :
       {Case{Transport::kShm, 1, 0}, Case{Transport::kUdp, 0, 1}, Case{Transport::kBoth, 1, 1}}) {
    const fdds::DomainParticipantQos qos = MakeParticipantQos(Options(c.transport, "q"));
    EXPECT_FALSE(qos.transport().use_builtin_transports);
    int shm = 0;
    int udp = 0;
    for (const auto& descriptor : qos.transport().user_transports) {
      shm += std::dynamic_pointer_cast<rtps::SharedMemTransportDescriptor>(descriptor) != nullptr;
      udp += std::dynamic_pointer_cast<rtps::UDPv4TransportDescriptor>(descriptor) != nullptr;
    }
    EXPECT_EQ(qos.transport().user_transports.size(), static_cast<std::size_t>(c.shm + c.udp));
    EXPECT_EQ(shm, c.shm) << TransportName(c.transport);
    EXPECT_EQ(udp, c.udp) << TransportName(c.transport);
  }
}

TEST(DdsParticipant, TopicTypeClashesAreConfigErrors) {
  Participant participant(Options(Transport::kShm, "clash"));
  BytesWriter writer(participant, UniqueTopic("clash"), kType, QosProfileByName("sensor"), 100);
  EXPECT_THROW(
      BytesWriter(participant, UniqueTopic("clash"), "vtp::Other", QosProfileByName("sensor"), 100),
      ConfigError);
  EXPECT_THROW(
      BytesWriter(participant, UniqueTopic("other"), kType, QosProfileByName("sensor"), 200),
      ConfigError);
  // Same topic and type again: shared, fine.
  BytesWriter second(participant, UniqueTopic("clash"), kType, QosProfileByName("sensor"), 100);
}

TEST(DdsBytesWriter, OversizedPayloadIsRefusedAndCounted) {
  Participant participant(Options(Transport::kShm, "oversize"));
  BytesWriter writer(participant, UniqueTopic("oversize"), "vtp::Small", QosProfileByName("sensor"),
                     16);
  EXPECT_TRUE(writer.Write(Bytes(16, 1)));
  EXPECT_FALSE(writer.Write(Bytes(17, 1)));
  EXPECT_EQ(writer.written(), 1u);
  EXPECT_EQ(writer.failed(), 1u);
}

// ---------------------------------------------------------------- round trips

class DdsRoundTrip : public ::testing::TestWithParam<Transport> {};

TEST_P(DdsRoundTrip, EveryPayloadArrivesOnceInOrderWithIdenticalBytes) {
  Participant writer_side(Options(GetParam(), "writer"));
  Participant reader_side(Options(GetParam(), "reader"));
  const std::string topic =
      UniqueTopic(std::string("round_trip_") + std::string(TransportName(GetParam())));
  const QosProfile qos = QosProfileByName("state", 16);
  Collector collector;
  BytesReader reader(reader_side, topic, kType, qos, collector.Callback());
  BytesWriter writer(writer_side, topic, kType, qos);
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));
  ASSERT_TRUE(reader.WaitForWriters(1, kTimeout));

  const std::vector<Bytes> payloads = {
      {}, {0x42}, {'h', 'e', 'l', 'l', 'o'}, Pattern(1000), Pattern(100 * 1024), {}, Pattern(3)};
  for (const Bytes& payload : payloads) ASSERT_TRUE(writer.Write(payload));
  ASSERT_TRUE(WaitUntil([&] { return collector.size() >= payloads.size(); }))
      << collector.size() << " of " << payloads.size();
  EXPECT_TRUE(writer.WaitForAcknowledgments(kTimeout));
  std::this_thread::sleep_for(100ms);  // room for a duplicate to show up

  const std::vector<Collector::Sample> samples = collector.samples();
  ASSERT_EQ(samples.size(), payloads.size());
  for (std::size_t i = 0; i < payloads.size(); ++i) {
    EXPECT_EQ(samples[i].bytes, payloads[i]) << "sample " << i;
    EXPECT_EQ(samples[i].meta.sequence_number, i + 1);
    EXPECT_EQ(samples[i].meta.writer_guid, samples[0].meta.writer_guid);
  }
  EXPECT_EQ(reader.received(), payloads.size());
  EXPECT_EQ(reader.undecodable(), 0u);
  EXPECT_EQ(writer.failed(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Transports, DdsRoundTrip,
                         ::testing::Values(Transport::kShm, Transport::kUdp, Transport::kBoth),
                         [](const ::testing::TestParamInfo<Transport>& info) {
                           return std::string(TransportName(info.param));
                         });

// A same-host `shm` participant and a `both` participant discover each other, either way
// round (Fast DDS 2.9 alone would not: with UDP present it announces and listens for
// discovery on UDP multicast only), and samples cross exactly once.
class DdsMixedTransports : public ::testing::TestWithParam<std::pair<Transport, Transport>> {
 protected:
  void SetUp() override { SetIntraprocessDelivery(false); }
};

TEST_P(DdsMixedTransports, ShmAndBothTalk) {
  const auto [writer_transport, reader_transport] = GetParam();
  Participant writer_side(Options(writer_transport, "writer"));
  Participant reader_side(Options(reader_transport, "reader"));
  const std::string topic =
      UniqueTopic(std::string("mixed_") + std::string(TransportName(writer_transport)) + "_" +
                  std::string(TransportName(reader_transport)));
  const QosProfile qos = QosProfileByName("state", 16);
  Collector collector;
  BytesReader reader(reader_side, topic, kType, qos, collector.Callback());
  BytesWriter writer(writer_side, topic, kType, qos);
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));
  ASSERT_TRUE(reader.WaitForWriters(1, kTimeout));
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(writer.Write(Pattern(100 + i)));
  ASSERT_TRUE(WaitUntil([&] { return collector.size() >= 5; })) << collector.size();
  EXPECT_TRUE(writer.WaitForAcknowledgments(kTimeout));
  std::this_thread::sleep_for(100ms);  // room for a duplicate to show up
  const std::vector<Collector::Sample> samples = collector.samples();
  ASSERT_EQ(samples.size(), 5u);
  for (std::size_t i = 0; i < samples.size(); ++i) EXPECT_EQ(samples[i].bytes, Pattern(100 + i));
}

INSTANTIATE_TEST_SUITE_P(Pairs, DdsMixedTransports,
                         ::testing::Values(std::pair{Transport::kShm, Transport::kBoth},
                                           std::pair{Transport::kBoth, Transport::kShm}),
                         [](const ::testing::TestParamInfo<std::pair<Transport, Transport>>& info) {
                           return std::string(TransportName(info.param.first)) + "_to_" +
                                  std::string(TransportName(info.param.second));
                         });

TEST(DdsBytesReader, LateJoinerGetsTransientLocalHistory) {
  Participant writer_side(Options(Transport::kBoth, "writer"));
  Participant reader_side(Options(Transport::kBoth, "reader"));
  const std::string topic = UniqueTopic("late_joiner");
  const QosProfile qos = QosProfileByName("state", 3);
  BytesWriter writer(writer_side, topic, kType, qos);
  for (std::uint8_t i = 1; i <= 5; ++i) ASSERT_TRUE(writer.Write(Bytes{i, i}));

  Collector collector;
  BytesReader reader(reader_side, topic, kType, qos, collector.Callback());
  ASSERT_TRUE(WaitUntil([&] { return collector.size() >= 3; })) << collector.size();
  EXPECT_TRUE(writer.WaitForAcknowledgments(kTimeout));
  std::this_thread::sleep_for(100ms);

  const std::vector<Collector::Sample> samples = collector.samples();
  ASSERT_EQ(samples.size(), 3u);  // the writer keeps the last `depth`
  for (std::size_t i = 0; i < 3; ++i) {
    const auto value = static_cast<std::uint8_t>(i + 3);
    EXPECT_EQ(samples[i].bytes, (Bytes{value, value}));
    EXPECT_EQ(samples[i].meta.sequence_number, i + 3);
  }
}

TEST(DdsBytesReader, SensorProfileDeliversBestEffort) {
  Participant writer_side(Options(Transport::kShm, "writer"));
  Participant reader_side(Options(Transport::kShm, "reader"));
  const std::string topic = UniqueTopic("sensor");
  const QosProfile qos = QosProfileByName("sensor", 1);
  Collector collector;
  BytesReader reader(reader_side, topic, kType, qos, collector.Callback());
  BytesWriter writer(writer_side, topic, kType, qos);
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));
  ASSERT_TRUE(reader.WaitForWriters(1, kTimeout));
  // Best effort may drop; keep publishing until one arrives.
  ASSERT_TRUE(WaitUntil([&] {
    writer.Write(Bytes{7, 8, 9});
    std::this_thread::sleep_for(10ms);
    return collector.size() >= 1;
  }));
  EXPECT_EQ(collector.samples()[0].bytes, (Bytes{7, 8, 9}));
}

// ------------------------------------------------------ undecodable samples

// Puts raw bytes on the wire as they are: what a broken or hostile peer could send.
class RawTopicType final : public fdds::TopicDataType {
 public:
  explicit RawTopicType(const char* name) {
    setName(name);
    m_typeSize = 1024;
    m_isGetKeyDefined = false;
    auto_fill_type_object(false);
    auto_fill_type_information(false);
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const auto& raw = *static_cast<Bytes*>(data);
    if (raw.size() > payload->max_size) return false;
    std::copy(raw.begin(), raw.end(), payload->data);
    payload->length = static_cast<std::uint32_t>(raw.size());
    payload->encapsulation = raw.size() > 1 && raw[1] == 0 ? CDR_BE : CDR_LE;
    return true;
  }
  bool deserialize(SerializedPayload_t* /*payload*/, void* /*data*/) override { return false; }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto size = static_cast<std::uint32_t>(static_cast<Bytes*>(data)->size());
    return [size] { return size; };
  }
  void* createData() override { return new Bytes(); }
  void deleteData(void* data) override { delete static_cast<Bytes*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

TEST(DdsBytesReader, CountsUndecodableSamplesAndKeepsGoing) {
  Participant rogue(Options(Transport::kShm, "rogue"));
  Participant reader_side(Options(Transport::kShm, "reader"));
  const std::string topic = UniqueTopic("undecodable");
  const QosProfile qos = QosProfileByName("state", 8);
  Collector collector;
  BytesReader reader(reader_side, topic, kType, qos, collector.Callback());

  fdds::TypeSupport raw_type(new RawTopicType(kType));
  ASSERT_EQ(raw_type.register_type(rogue.native()),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  fdds::Topic* raw_topic = rogue.native()->create_topic(topic, kType, fdds::TOPIC_QOS_DEFAULT);
  ASSERT_NE(raw_topic, nullptr);
  fdds::DataWriter* raw_writer =
      rogue.publisher()->create_datawriter(raw_topic, ToDataWriterQos(qos));
  ASSERT_NE(raw_writer, nullptr);
  ASSERT_TRUE(reader.WaitForWriters(1, kTimeout));
  // Both sides matched before writing, so no sample depends on the order of discovery.
  ASSERT_TRUE(WaitUntil([&] {
    fdds::PublicationMatchedStatus status;
    raw_writer->get_publication_matched_status(status);
    return status.current_count >= 1;
  }));

  Bytes lying = {0x00, 0x01, 0x00, 0x00, 0xE8, 0x03, 0x00, 0x00, 1, 2, 3};  // claims 1000
  Bytes truncated = {0x00, 0x01, 0x00};
  Bytes good = {0x00, 0x01, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 9, 8};
  ASSERT_TRUE(raw_writer->write(&lying));
  ASSERT_TRUE(raw_writer->write(&truncated));
  ASSERT_TRUE(raw_writer->write(&good));
  EXPECT_EQ(raw_writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(15, 0)),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  ASSERT_TRUE(WaitUntil([&] { return reader.received() + reader.undecodable() >= 3; }))
      << reader.received() << " received, " << reader.undecodable() << " undecodable";
  EXPECT_EQ(reader.undecodable(), 2u);
  EXPECT_EQ(reader.received(), 1u);
  ASSERT_EQ(collector.size(), 1u);
  EXPECT_EQ(collector.samples()[0].bytes, (Bytes{9, 8}));

  rogue.publisher()->delete_datawriter(raw_writer);
  rogue.native()->delete_topic(raw_topic);
}

// ------------------------------------------- which transport carries the data

// User-data DATA/DATA_FRAG submessages that counting participants received over UDP.
std::atomic<int> g_udp_user_data{0};

// How many DATA or DATA_FRAG submessages from user (non-builtin) writers `message`, an
// RTPS message, holds.
int CountUserData(const std::uint8_t* message, std::uint32_t size) {
  constexpr std::uint8_t kData = 0x15;
  constexpr std::uint8_t kDataFrag = 0x16;
  int count = 0;
  std::uint32_t pos = 20;  // "RTPS", version, vendor id, GUID prefix
  while (pos + 4 <= size) {
    const std::uint8_t id = message[pos];
    const bool little_endian = (message[pos + 1] & 0x01) != 0;
    const std::uint32_t length = little_endian ? message[pos + 2] | (message[pos + 3] << 8)
                                               : (message[pos + 2] << 8) | message[pos + 3];
    const std::uint32_t body = pos + 4;
    // Body: extraFlags, octetsToInlineQos, readerId, writerId; the writerId's last octet
    // is its entity kind, whose top bits are set for builtin (discovery) writers.
    if ((id == kData || id == kDataFrag) && body + 12 <= size && (message[body + 11] & 0xC0) == 0) {
      ++count;
    }
    if (length == 0) break;  // the last submessage runs to the end
    pos = body + length;
  }
  return count;
}

// Wraps UDPv4 and counts the user data it receives. (Counting in send() would not do:
// every transport's send() sees every destination, and skips those of other kinds.)
class CountingUdpTransport final : public eprosima::fastdds::rtps::ChainingTransport {
 public:
  explicit CountingUdpTransport(const eprosima::fastdds::rtps::ChainingTransportDescriptor& d)
      : ChainingTransport(d) {}

  eprosima::fastdds::rtps::TransportDescriptorInterface* get_configuration() override {
    return low_level_transport_->get_configuration();
  }

  bool send(eprosima::fastrtps::rtps::SenderResource* low_sender_resource,
            const eprosima::fastrtps::rtps::octet* buffer, std::uint32_t size,
            eprosima::fastrtps::rtps::LocatorsIterator* begin,
            eprosima::fastrtps::rtps::LocatorsIterator* end,
            const std::chrono::steady_clock::time_point& timeout) override {
    return low_sender_resource->send(buffer, size, begin, end, timeout);
  }

  void receive(eprosima::fastdds::rtps::TransportReceiverInterface* next,
               const eprosima::fastrtps::rtps::octet* buffer, std::uint32_t size,
               const eprosima::fastrtps::rtps::Locator_t& local,
               const eprosima::fastrtps::rtps::Locator_t& remote) override {
    g_udp_user_data.fetch_add(CountUserData(buffer, size));
    next->OnDataReceived(buffer, size, local, remote);
  }
};

struct CountingUdpDescriptor final : eprosima::fastdds::rtps::ChainingTransportDescriptor {
  CountingUdpDescriptor()
      : ChainingTransportDescriptor(
            std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>()) {}
  eprosima::fastdds::rtps::TransportInterface* create_transport() const override {
    return new CountingUdpTransport(*this);
  }
};

// Participant QoS for `transport` whose UDP transport counts incoming user data.
fdds::DomainParticipantQos CountingQos(Transport transport) {
  fdds::DomainParticipantQos qos = MakeParticipantQos(Options(transport, "counting"));
  for (auto& descriptor : qos.transport().user_transports) {
    if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(descriptor)) {
      descriptor = std::make_shared<CountingUdpDescriptor>();
    }
  }
  return qos;
}

// Sends a few payloads (one fragmented) to a counting participant; returns how many
// arrived.
std::size_t SendToCountingParticipant(Transport transport, const std::string& name) {
  Participant writer_side(Options(transport, "writer"));
  Participant reader_side(TestDomain(), CountingQos(transport));
  const std::string topic = UniqueTopic(name);
  const QosProfile qos = QosProfileByName("state", 8);
  Collector collector;
  BytesReader reader(reader_side, topic, kType, qos, collector.Callback());
  BytesWriter writer(writer_side, topic, kType, qos);
  EXPECT_TRUE(writer.WaitForReaders(1, kTimeout));
  EXPECT_TRUE(reader.WaitForWriters(1, kTimeout));
  for (const Bytes& payload : {Bytes{1}, Pattern(100 * 1024), Bytes{2}}) writer.Write(payload);
  EXPECT_TRUE(WaitUntil([&] { return collector.size() >= 3; }));
  EXPECT_TRUE(writer.WaitForAcknowledgments(kTimeout));
  return collector.size();
}

TEST(DdsTransports, UdpOnlyUserDataIsSeenByTheCounter) {
  g_udp_user_data = 0;
  EXPECT_EQ(SendToCountingParticipant(Transport::kUdp, "count_udp"), 3u);
  EXPECT_GT(g_udp_user_data.load(), 0);  // the counter works
}

TEST(DdsTransports, BothDeliversSameHostUserDataOverSharedMemoryOnly) {
  g_udp_user_data = 0;
  EXPECT_EQ(SendToCountingParticipant(Transport::kBoth, "count_both"), 3u);
  EXPECT_EQ(g_udp_user_data.load(), 0);
}

}  // namespace
}  // namespace vtp::dds
