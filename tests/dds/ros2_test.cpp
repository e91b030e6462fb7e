// ROS 2 output against real Fast DDS participants (no mocks): the byte layout of the
// geometry_msgs types, hand-computed; the mappings; and MakeRos2Publisher's samples
// received by a plain DataReader in another participant over UDP and decoded field by
// field with an independent decoder driven by tests/dds/idl/geometry_msgs.idl; the QoS
// ROS 2's own profiles match; and the stamps of a real-time run in UTC.

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "dds/participant.h"
#include "dds/qos_profile.h"
#include "dds/ros2/geometry_msgs.h"
#include "dds/ros2/geometry_msgs_cdr.h"
#include "dds/ros2/ros2_topic_type.h"
#include "dds/ros2/ros2_writer.h"
#include "pipeline/clock.h"
#include "pipeline/config_error.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "pipeline/stage.h"
#include "record/log_reader.h"
#include "stages/builtin_catalog.h"
#include "stages/dds/dds_endpoint.h"
#include "stages/dds/ros2_mapping.h"
#include "stages/dds/ros2_publisher.h"
#include "stages/fusion/fusion_types.h"
#include "stages/tactile/tactile_frame.h"
#include "stages/vision/vision_types.h"
#include "tests/dds/idl_cdr.h"
#include "tests/testing/temp_path.h"

#if defined(__SANITIZE_ADDRESS__)
// Fast DDS 2.9 deletes its statistics writer through the wrong type (see dds_bytes_test).
extern "C" const char* __asan_default_options() { return "new_delete_type_mismatch=0"; }
#endif

namespace vtp {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace r2 = dds::ros2;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using testing::CdrField;
using Bytes = std::vector<std::uint8_t>;
using namespace std::chrono_literals;

constexpr auto kTimeout = 15000ms;  // bounds only a failure; ASan shares two cores
constexpr const char* kIdlPath = "tests/dds/idl/geometry_msgs.idl";

class NoIntraprocess : public ::testing::Environment {
 public:
  void SetUp() override { dds::SetIntraprocessDelivery(false); }
};
[[maybe_unused]] const auto* const kEnvironment =
    ::testing::AddGlobalTestEnvironment(new NoIntraprocess);

int TestDomain() { return static_cast<int>(::getpid() % 200) + 1; }

const std::map<std::string, testing::IdlStruct>& Idl() {
  static const auto idl = testing::ParseIdlFile(kIdlPath);
  return idl;
}

template <class T>
Bytes SerializeWithTopicType(T message) {
  r2::Ros2TopicType<T> type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&message)());
  EXPECT_TRUE(type.serialize(&message, &payload));
  return Bytes(payload.data, payload.data + payload.length);
}

std::map<std::string, CdrField> ByPath(const std::vector<CdrField>& fields) {
  std::map<std::string, CdrField> out;
  for (const CdrField& f : fields) out[f.path] = f;
  return out;
}

double D(const CdrField& f) { return std::get<double>(f.value); }

void PutLe(Bytes& bytes, std::size_t offset, const void* value, std::size_t size) {
  if (bytes.size() < offset + size) bytes.resize(offset + size, 0);
  std::memcpy(bytes.data() + offset, value, size);  // x86-64 and aarch64 are little-endian
}

// --- Layout, hand-computed -------------------------------------------------------------

TEST(Ros2Layout, TwistStampedBytesAtHandComputedOffsets) {
  r2::TwistStamped m;
  m.header.stamp = {12, 345'000'000u};
  m.header.frame_id = "tool";  // 4 chars: string length 5, ends at body 17, pad to 24
  m.twist.linear = {0.1, -0.2, 0.3};
  m.twist.angular = {-1.5, 2.5, 3.25};
  const Bytes got = SerializeWithTopicType(m);

  Bytes want = {0x00, 0x01, 0x00, 0x00};  // CDR_LE encapsulation, options 0
  const std::size_t b = 4;                // body starts after the encapsulation
  const std::int32_t sec = 12;
  const std::uint32_t nanosec = 345'000'000u, length = 5;
  PutLe(want, b + 0, &sec, 4);
  PutLe(want, b + 4, &nanosec, 4);
  PutLe(want, b + 8, &length, 4);
  PutLe(want, b + 12, "tool", 5);  // with its NUL; body 17..23 is padding (zero)
  const double doubles[6] = {0.1, -0.2, 0.3, -1.5, 2.5, 3.25};
  for (int i = 0; i < 6; ++i) PutLe(want, b + 24 + 8 * i, &doubles[i], 8);
  ASSERT_EQ(want.size(), 4u + 72u);
  EXPECT_EQ(got, want);
  EXPECT_EQ(r2::SerializedSampleBytes<r2::TwistStamped>(4), 76u);

  // The independent decoder finds each field at the same offset.
  const auto fields = ByPath(testing::DecodeCdr(Idl(), "geometry_msgs::msg::TwistStamped", got));
  const std::map<std::string, std::size_t> offsets = {
      {"header.stamp.sec", 0}, {"header.stamp.nanosec", 4}, {"header.frame_id", 8},
      {"twist.linear.x", 24},  {"twist.linear.y", 32},      {"twist.linear.z", 40},
      {"twist.angular.x", 48}, {"twist.angular.y", 56},     {"twist.angular.z", 64}};
  ASSERT_EQ(fields.size(), offsets.size());
  for (const auto& [path, offset] : offsets) EXPECT_EQ(fields.at(path).offset, offset) << path;
}

TEST(Ros2Layout, DoublesAlignToEightRelativeToTheBodyForEveryFrameIdLength) {
  for (std::size_t n = 0; n <= 20; ++n) {
    r2::PoseStamped m;
    m.header.frame_id = std::string(n, 'f');
    m.pose.orientation = {0, 0, 0, 1};
    const Bytes got = SerializeWithTopicType(m);
    const std::size_t first = (12 + n + 1 + 7) / 8 * 8;
    EXPECT_EQ(r2::FirstDoubleOffset(static_cast<std::uint32_t>(n)), first);
    EXPECT_EQ(got.size(), 4 + first + 7 * 8) << "frame_id of " << n;
    const auto fields = ByPath(testing::DecodeCdr(Idl(), "geometry_msgs::msg::PoseStamped", got));
    EXPECT_EQ(fields.at("pose.position.x").offset, first) << n;
    EXPECT_EQ(fields.at("pose.orientation.w").offset, first + 48) << n;
    EXPECT_EQ(D(fields.at("pose.orientation.w")), 1.0);
    EXPECT_EQ(std::get<std::string>(fields.at("header.frame_id").value), m.header.frame_id);
  }
}

TEST(Ros2Layout, TopicTypesHaveRos2NamesNonZeroSizesAndNoKey) {
  r2::Ros2TopicType<r2::TwistStamped> twist;
  r2::Ros2TopicType<r2::PoseStamped> pose;
  r2::Ros2TopicType<r2::WrenchStamped> wrench;
  EXPECT_STREQ(twist.getName(), "geometry_msgs::msg::dds_::TwistStamped_");
  EXPECT_STREQ(pose.getName(), "geometry_msgs::msg::dds_::PoseStamped_");
  EXPECT_STREQ(wrench.getName(), "geometry_msgs::msg::dds_::WrenchStamped_");
  EXPECT_EQ(twist.m_typeSize, 4u + 272u + 48u);  // frame_id of 255: 12 + 256 → 272
  EXPECT_EQ(pose.m_typeSize, 4u + 272u + 56u);
  EXPECT_FALSE(twist.m_isGetKeyDefined);
  r2::TwistStamped m;
  m.header.frame_id = "abc";
  EXPECT_EQ(twist.getSerializedSizeProvider(&m)(), 4u + 16u + 48u);
}

TEST(Ros2Layout, RoundTripsAndReadsBigEndianAndRejectsGarbage) {
  r2::WrenchStamped m;
  m.header = {{-3, 7u}, "sensor"};
  m.wrench = {{1, 2, 3}, {4, 5, 6}};
  Bytes bytes = SerializeWithTopicType(m);
  r2::Ros2TopicType<r2::WrenchStamped> type;
  SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  r2::WrenchStamped back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  EXPECT_EQ(back.header.stamp.sec, -3);
  EXPECT_EQ(back.header.frame_id, "sensor");
  EXPECT_EQ(back.wrench.torque.z, 6);

  // The same sample in big-endian CDR, byte-swapped field by field by hand.
  Bytes be = bytes;
  be[1] = 0x00;
  auto swap = [&](std::size_t at, std::size_t size) {
    for (std::size_t i = 0; i < size / 2; ++i) std::swap(be[at + i], be[at + size - 1 - i]);
  };
  swap(4 + 0, 4);
  swap(4 + 4, 4);
  swap(4 + 8, 4);
  for (int i = 0; i < 6; ++i) swap(4 + 24 + 8 * static_cast<std::size_t>(i), 8);
  std::memcpy(payload.data, be.data(), be.size());
  r2::WrenchStamped from_be;
  ASSERT_TRUE(type.deserialize(&payload, &from_be));
  EXPECT_EQ(from_be.header.stamp.nanosec, 7u);
  EXPECT_EQ(from_be.wrench.force.y, 2);
  const auto fields = ByPath(testing::DecodeCdr(Idl(), "geometry_msgs::msg::WrenchStamped", be));
  EXPECT_EQ(D(fields.at("wrench.torque.x")), 4);

  // Truncated, wrong encapsulation (PL_CDR), or a string length beyond the buffer.
  payload.length = 20;
  EXPECT_FALSE(type.deserialize(&payload, &back));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  payload.data[1] = 0x03;
  EXPECT_FALSE(type.deserialize(&payload, &back));
  payload.data[1] = 0x01;
  payload.data[4 + 8] = 0xff;
  EXPECT_FALSE(type.deserialize(&payload, &back));

  // A frame_id beyond the bound is refused, not truncated.
  m.header.frame_id = std::string(r2::kMaxFrameIdBytes + 1, 'x');
  SerializedPayload_t big(type.m_typeSize + 64);
  EXPECT_FALSE(type.serialize(&m, &big));
}

// --- Mappings ---------------------------------------------------------------------------

TEST(Ros2Mapping, TimeFromNsSplitsLikeRclcpp) {
  EXPECT_EQ(r2::TimeFromNs(1'500'000'001).sec, 1);
  EXPECT_EQ(r2::TimeFromNs(1'500'000'001).nanosec, 500'000'001u);
  EXPECT_EQ(r2::TimeFromNs(-1).sec, -1);
  EXPECT_EQ(r2::TimeFromNs(-1).nanosec, 999'999'999u);
  EXPECT_EQ(r2::TimeFromNs(0).nanosec, 0u);
}

TEST(Ros2Mapping, ContactSetWrenchIsTheNormalLoadAndItsMomentAboutTheOrigin) {
  ContactSet set;
  set.sensor_id = 3;
  set.count = 2;
  set.contacts[0].force_n = 2.0;
  set.contacts[0].x_m = 0.01;
  set.contacts[0].y_m = 0.02;
  set.contacts[1].force_n = 1.0;
  set.contacts[1].x_m = -0.005;
  set.contacts[1].y_m = 0.004;
  set.contacts[2].force_n = 100;  // beyond count: ignored
  r2::WrenchStamped w;
  ASSERT_TRUE(io::ToRos2(set, 2'000'000'123, "", w));
  EXPECT_EQ(w.header.frame_id, "tactile_3");
  EXPECT_EQ(w.header.stamp.sec, 2);
  EXPECT_EQ(w.header.stamp.nanosec, 123u);
  EXPECT_DOUBLE_EQ(w.wrench.force.z, 3.0);
  EXPECT_DOUBLE_EQ(w.wrench.force.x, 0.0);
  EXPECT_DOUBLE_EQ(w.wrench.force.y, 0.0);
  // τ = Σ (x, y, 0) × (0, 0, f) = (Σ y f, −Σ x f, 0).
  EXPECT_DOUBLE_EQ(w.wrench.torque.x, 0.02 * 2 + 0.004 * 1);
  EXPECT_DOUBLE_EQ(w.wrench.torque.y, -(0.01 * 2 - 0.005 * 1));
  EXPECT_DOUBLE_EQ(w.wrench.torque.z, 0.0);
  // Centre of pressure recovered from the wrench.
  EXPECT_NEAR(-w.wrench.torque.y / w.wrench.force.z, (0.01 * 2 - 0.005) / 3, 1e-15);

  // On a cylinder each normal force points along its own normal.
  ContactSet cyl;
  cyl.count = 1;
  cyl.contacts[0].force_n = 2.0;
  cyl.contacts[0].phi_rad = 0.5;
  ASSERT_TRUE(io::ToRos2(cyl, 0, "finger", w));
  EXPECT_EQ(w.header.frame_id, "finger");
  EXPECT_DOUBLE_EQ(w.wrench.force.x, 2.0 * std::sin(0.5));
  EXPECT_DOUBLE_EQ(w.wrench.force.z, 2.0 * std::cos(0.5));

  ContactSet none;
  ASSERT_TRUE(io::ToRos2(none, 0, "", w));
  EXPECT_EQ(w.wrench.force.z, 0.0);
}

TEST(Ros2Mapping, MarkerPosePrefersWorldAndSkipsInvalid) {
  MarkerPose pose;
  pose.camera_id = 2;
  pose.valid = true;
  pose.X_CO.translation_m = {0.1, 0.2, 0.3};
  pose.X_CO.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  r2::PoseStamped out;
  ASSERT_TRUE(io::ToRos2(pose, 5, "", out));
  EXPECT_EQ(out.header.frame_id, "camera_2");
  EXPECT_DOUBLE_EQ(out.pose.position.y, 0.2);
  EXPECT_NEAR(out.pose.orientation.z, std::sin(0.15), 1e-15);
  EXPECT_NEAR(out.pose.orientation.w, std::cos(0.15), 1e-15);

  pose.has_world = true;
  pose.X_WO.translation_m = {1, 2, 3};
  ASSERT_TRUE(io::ToRos2(pose, 5, "", out));
  EXPECT_EQ(out.header.frame_id, "world");
  EXPECT_DOUBLE_EQ(out.pose.position.z, 3);
  EXPECT_DOUBLE_EQ(out.pose.orientation.w, 1);

  pose.valid = false;
  EXPECT_FALSE(io::ToRos2(pose, 5, "", out));
}

TEST(Ros2Mapping, TwistFrameIsExpressedInThenBase) {
  Twist twist;
  twist.base = FixedString<32>("world");
  twist.linear_m_s = {1, 2, 3};
  r2::TwistStamped out;
  ASSERT_TRUE(io::ToRos2(twist, 0, "", out));
  EXPECT_EQ(out.header.frame_id, "world");
  twist.expressed_in = FixedString<32>("tool");
  ASSERT_TRUE(io::ToRos2(twist, 0, "", out));
  EXPECT_EQ(out.header.frame_id, "tool");
  EXPECT_EQ(out.twist.linear.z, 3);
}

// --- Over DDS: a plain DataReader in another participant -------------------------------

// Captures the serialized payload of whatever arrives, so the test decodes it itself.
struct RawSample {
  Bytes bytes;
};
class RawCaptureType final : public fdds::TopicDataType {
 public:
  explicit RawCaptureType(const std::string& name) {
    setName(name.c_str());
    m_typeSize = 4096;
    m_isGetKeyDefined = false;
    auto_fill_type_object(false);
    auto_fill_type_information(false);
  }
  bool serialize(void*, SerializedPayload_t*) override { return false; }
  bool deserialize(SerializedPayload_t* payload, void* data) override {
    static_cast<RawSample*>(data)->bytes.assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void*) override {
    return [] { return 4096u; };
  }
  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

struct Discovered {
  std::string topic;
  std::string type;
};

class DiscoveryListener final : public fdds::DomainParticipantListener {
 public:
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex);
    writers.push_back({info.info.topicName().to_string(), info.info.typeName().to_string()});
  }
  std::mutex mutex;
  std::vector<Discovered> writers;
};

class CaptureListener final : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader* reader) override {
    RawSample sample;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::int64_t received_utc_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                               std::chrono::system_clock::now().time_since_epoch())
                                               .count();
      std::lock_guard<std::mutex> lock(mutex);
      samples.push_back(sample.bytes);
      received_utc.push_back(received_utc_ns);
    }
  }
  std::mutex mutex;
  std::vector<Bytes> samples;
  std::vector<std::int64_t> received_utc;  // system clock when each sample was taken, ns
};

// An independent subscriber: its own participant, the ROS 2 type name from the IDL's
// struct name by rosidl's rule, and "rt/" + topic.
class Ros2Subscriber {
 public:
  Ros2Subscriber(const std::string& idl_struct, const std::string& topic)
      : Ros2Subscriber(idl_struct, topic,
                       dds::ToDataReaderQos(dds::QosProfileByName("state", 10))) {}
  /// With the reader QoS a ROS 2 node would use (ros2_test's Ros2DefaultQos, Ros2SensorDataQos).
  Ros2Subscriber(const std::string& idl_struct, const std::string& topic,
                 const fdds::DataReaderQos& reader_qos)
      : participant_({.domain_id = TestDomain(),
                      .transport = dds::Transport::kUdp,
                      .name = "ros2_test_sub"}) {
    // Mask none: discovery callbacks still come, while data callbacks stay with the reader
    // (a participant listener with data_on_readers would take them).
    participant_.native()->set_listener(&discovery_, fdds::StatusMask::none());
    const std::string type_name = testing::Ros2DdsTypeName(idl_struct);
    fdds::TypeSupport type(new RawCaptureType(type_name));
    EXPECT_EQ(type.register_type(participant_.native()), ReturnCode_t::RETCODE_OK);
    topic_ = participant_.native()->create_topic("rt/" + topic, type_name, fdds::TOPIC_QOS_DEFAULT);
    reader_ = participant_.subscriber()->create_datareader(topic_, reader_qos, &capture_);
    if (reader_ == nullptr) throw std::runtime_error("no reader");
  }
  ~Ros2Subscriber() {
    participant_.native()->set_listener(nullptr);
    reader_->set_listener(nullptr);
    participant_.subscriber()->delete_datareader(reader_);
    participant_.native()->delete_topic(topic_);
  }
  int matched() {
    fdds::SubscriptionMatchedStatus status;
    reader_->get_subscription_matched_status(status);
    return status.current_count;
  }
  bool WaitMatched() {
    return WaitUntil([&] {
      fdds::SubscriptionMatchedStatus status;
      reader_->get_subscription_matched_status(status);
      return status.current_count >= 1;
    });
  }
  bool WaitSamples(std::size_t n) {
    return WaitUntil([&] {
      std::lock_guard<std::mutex> lock(capture_.mutex);
      return capture_.samples.size() >= n;
    });
  }
  std::vector<Bytes> samples() {
    std::lock_guard<std::mutex> lock(capture_.mutex);
    return capture_.samples;
  }
  std::vector<std::int64_t> received_utc() {
    std::lock_guard<std::mutex> lock(capture_.mutex);
    return capture_.received_utc;
  }
  std::vector<Discovered> writers() {
    std::lock_guard<std::mutex> lock(discovery_.mutex);
    return discovery_.writers;
  }

  static bool WaitUntil(const std::function<bool()>& done) {
    const auto deadline = std::chrono::steady_clock::now() + kTimeout;
    while (!done()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(2ms);
    }
    return true;
  }

 private:
  dds::Participant participant_;
  DiscoveryListener discovery_;
  CaptureListener capture_;
  fdds::Topic* topic_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

// Two stages joined by an edge: Emit on `out`, MakeRos2Publisher reads `in`.
template <Payload T>
struct Link {
  struct Source final : Stage {
    std::string_view kind() const override { return "TestSource"; }
    void Process() override {}
    OutputPort<T> out{*this, "out"};
  };
  struct Sink final : Stage {
    std::string_view kind() const override { return "DdsPublish"; }
    void Process() override {}
    InputPort<T> in{*this, "in"};
  };
  Link() {
    source.set_name("source");
    sink.set_name("publish");
    source.set_clock(&clock);
    sink.set_clock(&clock);
    edge = ConnectPorts(source.out, sink.in, 16, Overflow::kDropNewest);
  }
  SimulatedClock clock;
  Source source;
  Sink sink;
  std::unique_ptr<EdgeBase> edge;
};

std::string UniqueTopic(const std::string& name) {
  return "vtp_test_" + std::to_string(::getpid()) + "/" + name;
}

struct EndToEnd {
  std::vector<CdrField> fields;
  std::vector<Discovered> writers;
  std::string dds_topic;
};

// Publishes `payload` at graph time `stamp_ns` through MakeRos2Publisher and returns what
// the independent subscriber decoded.
template <Payload T>
EndToEnd SendOne(const T& payload, std::int64_t stamp_ns, const std::string& idl_struct,
                 const std::string& expected_ros2_type, const std::string& frame_id) {
  EndToEnd result;
  const std::string topic = UniqueTopic(std::string(T::kTypeName));
  result.dds_topic = "rt/" + topic;
  Ros2Subscriber subscriber(idl_struct, topic);
  dds::Participant participant(
      {.domain_id = TestDomain(), .transport = dds::Transport::kUdp, .name = "ros2_test_pub"});
  auto publisher = io::MakeRos2Publisher(T::kTypeName, participant, topic,
                                         dds::QosProfileByName("state", 10), frame_id);
  EXPECT_NE(publisher, nullptr);
  if (publisher == nullptr) return result;
  EXPECT_EQ(publisher->ros2_type_name(), expected_ros2_type);
  EXPECT_TRUE(subscriber.WaitMatched());

  Link<T> link;
  EXPECT_FALSE(publisher->PublishNext(link.sink.in, 0));  // nothing waits yet
  link.clock.Set(stamp_ns);
  link.source.out.Emit(payload, stamp_ns - 1000);
  EXPECT_TRUE(publisher->PublishNext(link.sink.in, 0));
  EXPECT_TRUE(subscriber.WaitSamples(1));
  const auto samples = subscriber.samples();
  EXPECT_EQ(samples.size(), 1u);
  if (samples.empty()) return result;
  result.fields = testing::DecodeCdr(Idl(), idl_struct, samples[0]);
  result.writers = subscriber.writers();
  return result;
}

void ExpectDiscovered(const EndToEnd& e, const std::string& ros2_type) {
  bool found = false;
  for (const Discovered& w : e.writers) {
    if (w.topic == e.dds_topic) {
      found = true;
      EXPECT_EQ(w.type, ros2_type);
    }
  }
  std::string seen;
  for (const Discovered& w : e.writers) seen += " " + w.topic + " (" + w.type + ")";
  EXPECT_TRUE(found) << "no writer discovered on " << e.dds_topic << "; seen:" << seen;
}

TEST(Ros2OverDds, TwistStampedDecodesFieldByFieldFromTheIdl) {
  Twist twist;
  twist.expressed_in = FixedString<32>("tool0");
  twist.linear_m_s = {0.01, -0.02, 0.03};
  twist.angular_rad_s = {0.4, -0.5, 0.6};
  const auto e = SendOne(twist, 7'250'000'000, "geometry_msgs::msg::TwistStamped",
                         "geometry_msgs::msg::dds_::TwistStamped_", "");
  ExpectDiscovered(e, "geometry_msgs::msg::dds_::TwistStamped_");
  const auto f = ByPath(e.fields);
  ASSERT_EQ(f.size(), 9u);
  EXPECT_EQ(std::get<std::int64_t>(f.at("header.stamp.sec").value), 7);
  EXPECT_EQ(std::get<std::uint64_t>(f.at("header.stamp.nanosec").value), 250'000'000u);
  EXPECT_EQ(std::get<std::string>(f.at("header.frame_id").value), "tool0");
  EXPECT_EQ(f.at("twist.linear.x").offset, 24u);  // "tool0": 12 + 6 = 18 → 24
  EXPECT_EQ(D(f.at("twist.linear.x")), 0.01);
  EXPECT_EQ(D(f.at("twist.linear.y")), -0.02);
  EXPECT_EQ(D(f.at("twist.linear.z")), 0.03);
  EXPECT_EQ(D(f.at("twist.angular.x")), 0.4);
  EXPECT_EQ(D(f.at("twist.angular.y")), -0.5);
  EXPECT_EQ(D(f.at("twist.angular.z")), 0.6);
}

TEST(Ros2OverDds, PoseStampedDecodesFieldByFieldFromTheIdl) {
  MarkerPose pose;
  pose.valid = true;
  pose.has_world = true;
  pose.X_WO.translation_m = {0.5, -0.25, 1.125};
  pose.X_WO.rotation = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  const auto e = SendOne(pose, 1'000'000'007, "geometry_msgs::msg::PoseStamped",
                         "geometry_msgs::msg::dds_::PoseStamped_", "map");
  ExpectDiscovered(e, "geometry_msgs::msg::dds_::PoseStamped_");
  const auto f = ByPath(e.fields);
  ASSERT_EQ(f.size(), 10u);
  EXPECT_EQ(std::get<std::int64_t>(f.at("header.stamp.sec").value), 1);
  EXPECT_EQ(std::get<std::uint64_t>(f.at("header.stamp.nanosec").value), 7u);
  EXPECT_EQ(std::get<std::string>(f.at("header.frame_id").value), "map");
  EXPECT_EQ(f.at("pose.position.x").offset, 16u);  // "map": 12 + 4 = 16, no padding
  EXPECT_EQ(D(f.at("pose.position.x")), 0.5);
  EXPECT_EQ(D(f.at("pose.position.y")), -0.25);
  EXPECT_EQ(D(f.at("pose.position.z")), 1.125);
  EXPECT_EQ(D(f.at("pose.orientation.x")), 0.5);
  EXPECT_EQ(D(f.at("pose.orientation.y")), -0.5);
  EXPECT_EQ(D(f.at("pose.orientation.z")), 0.5);
  EXPECT_EQ(D(f.at("pose.orientation.w")), 0.5);
}

TEST(Ros2OverDds, WrenchStampedDecodesFieldByFieldFromTheIdl) {
  ContactSet set;
  set.sensor_id = 1;
  set.count = 1;
  set.contacts[0].force_n = 1.5;
  set.contacts[0].x_m = 0.002;
  set.contacts[0].y_m = -0.004;
  const auto e = SendOne(set, 42, "geometry_msgs::msg::WrenchStamped",
                         "geometry_msgs::msg::dds_::WrenchStamped_", "");
  ExpectDiscovered(e, "geometry_msgs::msg::dds_::WrenchStamped_");
  const auto f = ByPath(e.fields);
  ASSERT_EQ(f.size(), 9u);
  EXPECT_EQ(std::get<std::int64_t>(f.at("header.stamp.sec").value), 0);
  EXPECT_EQ(std::get<std::uint64_t>(f.at("header.stamp.nanosec").value), 42u);
  EXPECT_EQ(std::get<std::string>(f.at("header.frame_id").value), "tactile_1");
  EXPECT_EQ(f.at("wrench.force.x").offset, 24u);  // "tactile_1": 12 + 10 = 22 → 24
  EXPECT_EQ(D(f.at("wrench.force.z")), 1.5);
  EXPECT_EQ(D(f.at("wrench.force.x")), 0.0);
  EXPECT_DOUBLE_EQ(D(f.at("wrench.torque.x")), -0.004 * 1.5);
  EXPECT_DOUBLE_EQ(D(f.at("wrench.torque.y")), -0.002 * 1.5);
  EXPECT_EQ(D(f.at("wrench.torque.z")), 0.0);
}

TEST(Ros2Publisher, RejectsUnmappedTypesBadFrameIdsDuplicateTopicsAndWrongPorts) {
  dds::Participant participant({.domain_id = TestDomain(), .transport = dds::Transport::kUdp});
  const auto qos = dds::QosProfileByName("sensor", 1);
  EXPECT_EQ(io::MakeRos2Publisher("TactileFrame", participant, "x", qos, ""), nullptr);
  EXPECT_EQ(io::Ros2MappableTypes(), "ContactSet, MarkerPose, Twist");
  EXPECT_THROW(io::MakeRos2Publisher("Twist", participant, "x", qos, std::string(256, 'f')),
               ConfigError);
  EXPECT_THROW(io::MakeRos2Publisher("Twist", participant, "", qos, ""), ConfigError);
  const std::string topic = UniqueTopic("dup");
  auto first = io::MakeRos2Publisher("Twist", participant, topic, qos, "");
  ASSERT_NE(first, nullptr);
  EXPECT_THROW(io::MakeRos2Publisher("ContactSet", participant, topic, qos, ""), ConfigError);
  // Two ROS 2 topics of one type share the registered type.
  auto second = io::MakeRos2Publisher("Twist", participant, topic + "_2", qos, "");
  EXPECT_NE(second, nullptr);

  Link<ContactSet> wrong;
  EXPECT_THROW(first->PublishNext(wrong.sink.in, 0), std::invalid_argument);
}

// The QoS of a ROS 2 subscription made with rclcpp's defaults (rmw_qos_profile_default:
// reliable, volatile, keep last 10) and with rclcpp::SensorDataQoS (best effort, volatile,
// keep last 5), written out here as Fast DDS policies rather than taken from our profiles.
fdds::DataReaderQos Ros2ReaderQos(bool sensor_data) {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind =
      sensor_data ? fdds::BEST_EFFORT_RELIABILITY_QOS : fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = sensor_data ? 5 : 10;
  return qos;
}

// What `qos: auto` (DdsPublish's default) gives a stream decides which ROS 2 readers
// receive it: a twist (command-like: reliable, the cmd_vel convention) reaches a reader
// with ROS 2's default profile and one with its sensor-data profile; contacts (a sensor
// stream: best effort) reach the sensor-data reader only, as with a ROS 2 sensor driver.
template <Payload T>
void ExpectAutoQosReaches(const T& payload, const std::string& idl_struct, bool default_reader) {
  const std::string topic = UniqueTopic("auto_" + std::string(T::kTypeName));
  Ros2Subscriber ros2_default(idl_struct, topic, Ros2ReaderQos(false));
  Ros2Subscriber sensor_data(idl_struct, topic, Ros2ReaderQos(true));
  dds::Participant participant(
      {.domain_id = TestDomain(), .transport = dds::Transport::kUdp, .name = "ros2_auto_pub"});
  const io::DdsEndpoint endpoint =
      io::ResolveDdsEndpoint(topic, std::string(T::kTypeName), "auto", 4, TestDomain(), "udp");
  auto publisher = io::MakeRos2Publisher(T::kTypeName, participant, topic, endpoint.qos, "");
  ASSERT_NE(publisher, nullptr);
  ASSERT_TRUE(sensor_data.WaitMatched());
  if (default_reader) {
    ASSERT_TRUE(ros2_default.WaitMatched());
  } else {
    // Matching is decided at discovery, which the sensor-data reader has just done.
    std::this_thread::sleep_for(500ms);
    EXPECT_EQ(ros2_default.matched(), 0) << T::kTypeName << " must not match a reliable reader";
  }
  // The readers' match does not mean the writer has matched them yet (and a volatile
  // writer drops what it wrote before): publish every 10 ms until each reader that
  // should receive has 5 samples.
  Link<T> link;
  auto count = [](Ros2Subscriber& s) { return s.samples().size(); };
  for (int i = 0; i < 1000; ++i) {
    if (count(sensor_data) >= 5 && (!default_reader || count(ros2_default) >= 5)) break;
    link.clock.Set(1'000'000 * (i + 1));
    link.source.out.Emit(payload, 1'000'000 * i);
    EXPECT_TRUE(publisher->PublishNext(link.sink.in, 0));
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_GE(count(sensor_data), 5u);
  if (default_reader) {
    EXPECT_GE(count(ros2_default), 5u);
  } else {
    EXPECT_EQ(count(ros2_default), 0u);
    EXPECT_EQ(ros2_default.matched(), 0);
  }
}

TEST(Ros2Qos, AutoGivesCommandsReliabilityAndSensorStreamsBestEffort) {
  EXPECT_EQ(io::AutoQosProfile("Twist"), "command");
  EXPECT_EQ(io::AutoQosProfile("GripperCommand"), "command");
  EXPECT_EQ(io::AutoQosProfile("ContactSet"), "sensor");
  EXPECT_EQ(io::AutoQosProfile("TactileFrame"), "sensor");
  const dds::QosProfile command = dds::QosProfileByName("command", 10);
  EXPECT_EQ(command.reliability, dds::Reliability::kReliable);
  EXPECT_EQ(command.durability, dds::Durability::kVolatile);
}

TEST(Ros2Qos, ATwistReachesBothTheDefaultAndTheSensorDataReader) {
  Twist twist;
  twist.linear_m_s = Eigen::Vector3d(0.1, 0, 0);
  ExpectAutoQosReaches(twist, "geometry_msgs::msg::TwistStamped", true);
}

TEST(Ros2Qos, ContactsReachTheSensorDataReaderOnly) {
  ContactSet contacts;
  contacts.count = 1;
  contacts.contacts[0].force_n = 1.5;
  ExpectAutoQosReaches(contacts, "geometry_msgs::msg::WrenchStamped", false);
}

// --- Stamps: UTC on what leaves a real-time run ---------------------------------------

// The demo's graph under the real-time clock (as `make demo` runs it), its twist read by a
// reader with ROS 2's default profile: header.stamp is the current UTC time, so tf and
// message_filters take it as fresh. Each stamp is compared with the system clock when the
// sample arrived (the stamp is the moment the fusion stage emitted the twist, so the
// difference is the delivery time, positive and small). The run's recording stamps the
// same twists with the same UTC times.
TEST(Ros2Stamps, TwistsOfARealTimeRunCarryTheCurrentUtcTimeAsItsRecordingDoes) {
  ::setenv("VTP_DDS_DOMAIN", std::to_string(TestDomain()).c_str(), 1);
  Ros2Subscriber reader("geometry_msgs::msg::TwistStamped", "vtp/twist", Ros2ReaderQos(false));
  std::unique_ptr<Graph> graph;
  const std::string log_path = vtp::testing::TempPath("run.vtlog");
  try {
    graph = Graph::Load("graphs/seed_visuotactile_manipulation.yaml", BuiltinCatalog(),
                        {"clock=realtime", "record.path=" + log_path});
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
  Executor executor(*graph, RunOptions{});
  executor.Start();
  constexpr std::size_t kSamples = 100;  // 0.4 s of the 250 Hz loop
  const bool received = reader.WaitSamples(kSamples);
  executor.RequestStop();
  executor.Join();
  ASSERT_FALSE(executor.failure()) << executor.failure()->message;
  ASSERT_TRUE(received) << reader.samples().size() << " of " << kSamples << " twists";
  const auto samples = reader.samples();
  const auto received_utc = reader.received_utc();
  std::vector<std::int64_t> delays;
  std::vector<std::int64_t> ros2_stamps;
  std::int64_t previous_stamp = 0;
  for (std::size_t i = 0; i < kSamples; ++i) {
    const auto f =
        ByPath(testing::DecodeCdr(Idl(), "geometry_msgs::msg::TwistStamped", samples[i]));
    const std::int64_t stamp_ns =
        std::get<std::int64_t>(f.at("header.stamp.sec").value) * 1'000'000'000 +
        static_cast<std::int64_t>(std::get<std::uint64_t>(f.at("header.stamp.nanosec").value));
    EXPECT_GT(stamp_ns, previous_stamp) << "sample " << i;
    previous_stamp = stamp_ns;
    ros2_stamps.push_back(stamp_ns);
    delays.push_back(received_utc[i] - stamp_ns);
  }
  std::sort(delays.begin(), delays.end());
  const std::int64_t median = delays[delays.size() / 2];
  std::printf("stamp to arrival over %zu twists: min %lld, median %lld, max %lld ns\n",
              delays.size(), static_cast<long long>(delays.front()), static_cast<long long>(median),
              static_cast<long long>(delays.back()));
  // A steady-clock stamp (seconds since boot) would be off by decades.
  EXPECT_GE(delays.front(), -1'000'000) << "stamped after it arrived: not this host's UTC";
  EXPECT_LE(median, 10'000'000) << "median delay " << median << " ns";
  EXPECT_LE(delays.back(), 1'000'000'000) << "largest delay " << delays.back() << " ns";

  auto log = record::LogReader::Open(log_path);
  std::vector<std::int64_t> recorded;
  record::LogRecord r;
  while (log->Next(r)) {
    const record::ChannelInfo* c = log->header().FindChannel(r.channel);
    if (c != nullptr && c->stream == "fusion.twist") recorded.push_back(r.stamp_ns);
  }
  std::remove(log_path.c_str());
  std::sort(recorded.begin(), recorded.end());
  ASSERT_GE(recorded.size(), kSamples);
  for (std::int64_t stamp : ros2_stamps) {
    EXPECT_TRUE(std::binary_search(recorded.begin(), recorded.end(), stamp))
        << "ROS 2 stamp " << stamp << " ns is not a recorded twist's stamp";
  }
}

}  // namespace
}  // namespace vtp
