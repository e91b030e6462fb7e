// dds_bench: vtpipe's DDS path against a raw Fast DDS publisher/subscriber of the same
// bytes, between two PROCESSES (fork), over shared memory and over UDP (loopback).
//
//   vtpipe: in-process struct -> protobuf (ToProto + SerializeToString) -> BytesWriter
//           ... BytesReader -> ParseFromArray + FromProto
//   raw:    the same bytes, serialized once up front, through a DataWriter/DataReader of
//           a minimal sequence<octet> TopicDataType written here, no parsing
//
// Latency: ping-pong, the child echoes each sample back; one-way = round trip / 2;
// p50 and p99 over kPings. Throughput: windows of kWindow samples, the child acks the
// last of each window; samples/s over kWindows windows. Both reliable, keep last 64,
// data sharing off, so every sample crosses the chosen transport. Payloads: a ContactSet
// with 8 contacts (~1 KB serialized) and a Twist. Ratios vtpipe / raw (goals: latency
// ≤ 1.2×, throughput ≥ 0.9×). Each configuration runs about a second, five times,
// alternating raw and vtpipe; the table gives medians.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "pipeline/dds/bytes_reader.h"
#include "pipeline/dds/bytes_writer.h"
#include "pipeline/dds/participant.h"
#include "pipeline/dds/qos_profile.h"
#include "schemas/fusion_convert.h"
#include "schemas/tactile_convert.h"
#include "stages/fusion/fusion_types.h"
#include "stages/tactile/tactile_frame.h"
#include "vtp/fusion.pb.h"
#include "vtp/tactile.pb.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using Bytes = std::vector<std::uint8_t>;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr int kPings = 2000;
constexpr int kWindow = 32;
constexpr int kWindows = 300;
constexpr int kDepth = 64;

// --- Payloads ----------------------------------------------------------------------------

enum class Payload { kContactSet, kTwist };

vtp::ContactSet MakeContactSet() {
  vtp::ContactSet set;
  set.sensor_id = 1;
  set.count = vtp::ContactSet::kMaxContacts;
  for (int i = 0; i < set.count; ++i) {
    auto& c = set.contacts[static_cast<std::size_t>(i)];
    c.id = i + 1;
    c.x_m = 0.001 * (i + 1.37);
    c.y_m = -0.0021 * (i + 0.71);
    c.force_n = 0.31 * (i + 1);
    c.orientation_rad = 0.1 * i - 0.3;
    c.eccentricity = 0.05 * i + 0.013;
    c.area_m2 = 2.5e-5 * (i + 1);
    c.peak_pressure_pa = 1234.5 * (i + 1);
    c.phi_rad = 0.0;
    c.taxels = 3 + i;
    c.shear_x_m = 1e-5 * (i + 0.3);
    c.shear_y_m = -2e-5 * (i + 0.7);
    c.velocity_x_m_s = 0.001 * (i + 0.1);
    c.velocity_y_m_s = -0.0007 * (i + 0.9);
  }
  return set;
}

vtp::Twist MakeTwist() {
  vtp::Twist t;
  t.body = vtp::FixedString<32>("tool");
  t.base = vtp::FixedString<32>("world");
  t.expressed_in = vtp::FixedString<32>("world");
  t.linear_m_s = {0.011, -0.022, 0.033};
  t.angular_rad_s = {0.1, 0.2, -0.3};
  return t;
}

// The vtpipe path's per-sample work: struct -> protobuf bytes, and back.
struct Codec {
  explicit Codec(Payload p) : payload(p) {}
  Payload payload;
  vtp::ContactSet set = MakeContactSet();
  vtp::Twist twist = MakeTwist();
  vtp::v1::ContactSet set_proto;
  vtp::v1::Twist twist_proto;
  std::string bytes;

  std::span<const std::uint8_t> Encode(std::uint32_t seq) {
    if (payload == Payload::kContactSet) {
      set.contacts[0].id = static_cast<std::int32_t>(seq);
      vtp::ToProto(set, &set_proto);
      set_proto.mutable_header()->set_seq(seq);
      set_proto.SerializeToString(&bytes);
    } else {
      vtp::ToProto(twist, &twist_proto);
      twist_proto.mutable_header()->set_seq(seq);
      twist_proto.SerializeToString(&bytes);
    }
    return {reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()};
  }
  bool Decode(std::span<const std::uint8_t> b) {
    if (payload == Payload::kContactSet) {
      return set_proto.ParseFromArray(b.data(), static_cast<int>(b.size())) &&
             vtp::FromProto(set_proto, &set);
    }
    return twist_proto.ParseFromArray(b.data(), static_cast<int>(b.size())) &&
           vtp::FromProto(twist_proto, &twist);
  }
};

Bytes SerializedOnce(Payload payload) {
  Codec codec(payload);
  const auto b = codec.Encode(0);
  return Bytes(b.begin(), b.end());
}

// --- Links: send bytes one way, receive the other way -------------------------------------

using Receive = std::function<void(std::span<const std::uint8_t>)>;

class Link {
 public:
  virtual ~Link() = default;
  virtual void Send(std::span<const std::uint8_t> bytes) = 0;
  virtual bool WaitMatched() = 0;
};

class VtpLink final : public Link {
 public:
  VtpLink(int domain, vtp::dds::Transport transport, const std::string& out, const std::string& in,
          Receive receive)
      : participant_({.domain_id = domain, .transport = transport, .name = "dds_bench_vtp"}),
        writer_(participant_, out, "vtp::Bench", vtp::dds::QosProfileByName("state", kDepth)),
        reader_(participant_, in, "vtp::Bench", vtp::dds::QosProfileByName("state", kDepth),
                [receive](std::span<const std::uint8_t> b, const vtp::dds::SampleMeta&) {
                  receive(b);
                }) {}
  void Send(std::span<const std::uint8_t> bytes) override { writer_.Write(bytes); }
  bool WaitMatched() override {
    return writer_.WaitForReaders(1, 10s) && reader_.WaitForWriters(1, 10s);
  }

 private:
  vtp::dds::Participant participant_;
  vtp::dds::BytesWriter writer_;
  vtp::dds::BytesReader reader_;
};

// The raw side: a minimal sequence<octet> type and plain Fast DDS entities.
struct RawSample {
  Bytes bytes;
};

class RawType final : public fdds::TopicDataType {
 public:
  RawType() {
    setName("vtp::Bench");
    m_typeSize = 8 + (1u << 20);
    m_isGetKeyDefined = false;
    auto_fill_type_object(false);
    auto_fill_type_information(false);
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const Bytes& b = static_cast<RawSample*>(data)->bytes;
    const auto n = static_cast<std::uint32_t>(b.size());
    if (payload->max_size < 8 + n) return false;
    const std::uint8_t header[4] = {0, 1, 0, 0};
    std::memcpy(payload->data, header, 4);
    std::memcpy(payload->data + 4, &n, 4);  // little-endian host
    std::memcpy(payload->data + 8, b.data(), n);
    payload->length = 8 + n;
    payload->encapsulation = CDR_LE;
    return true;
  }
  bool deserialize(SerializedPayload_t* payload, void* data) override {
    if (payload->length < 8) return false;
    std::uint32_t n = 0;
    std::memcpy(&n, payload->data + 4, 4);
    if (n > payload->length - 8) return false;
    auto& b = static_cast<RawSample*>(data)->bytes;
    b.assign(payload->data + 8, payload->data + 8 + n);
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto n = static_cast<std::uint32_t>(static_cast<RawSample*>(data)->bytes.size());
    return [n] { return 8 + n; };
  }
  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

class RawLink final : public Link, private fdds::DataReaderListener {
 public:
  RawLink(int domain, vtp::dds::Transport transport, const std::string& out, const std::string& in,
          Receive receive)
      : receive_(std::move(receive)) {
    fdds::DomainParticipantQos pqos = fdds::PARTICIPANT_QOS_DEFAULT;
    pqos.transport().use_builtin_transports = false;
    if (transport == vtp::dds::Transport::kShm) {
      pqos.transport().user_transports.push_back(
          std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
    } else {
      pqos.transport().user_transports.push_back(
          std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    }
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain), pqos);
    fdds::TypeSupport type(new RawType());
    type.register_type(participant_);
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    out_topic_ = participant_->create_topic(out, "vtp::Bench", fdds::TOPIC_QOS_DEFAULT);
    in_topic_ = participant_->create_topic(in, "vtp::Bench", fdds::TOPIC_QOS_DEFAULT);

    fdds::DataWriterQos wqos = fdds::DATAWRITER_QOS_DEFAULT;
    wqos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wqos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    wqos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    wqos.history().depth = kDepth;
    wqos.data_sharing().off();
    wqos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    wqos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100000000);
    writer_ = publisher_->create_datawriter(out_topic_, wqos);

    fdds::DataReaderQos rqos = fdds::DATAREADER_QOS_DEFAULT;
    rqos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    rqos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    rqos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    rqos.history().depth = kDepth;
    rqos.data_sharing().off();
    rqos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    reader_ = subscriber_->create_datareader(in_topic_, rqos, this);
  }
  ~RawLink() override {
    reader_->set_listener(nullptr);
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  void Send(std::span<const std::uint8_t> bytes) override {
    send_sample_.bytes.assign(bytes.begin(), bytes.end());
    writer_->write(&send_sample_);
  }
  bool WaitMatched() override {
    const auto deadline = Clock::now() + 10s;
    while (Clock::now() < deadline) {
      fdds::PublicationMatchedStatus p;
      fdds::SubscriptionMatchedStatus s;
      writer_->get_publication_matched_status(p);
      reader_->get_subscription_matched_status(s);
      if (p.current_count >= 1 && s.current_count >= 1) return true;
      std::this_thread::sleep_for(2ms);
    }
    return false;
  }

 private:
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&take_sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) receive_(take_sample_.bytes);
    }
  }

  Receive receive_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::Topic* out_topic_ = nullptr;
  fdds::Topic* in_topic_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  RawSample send_sample_;
  RawSample take_sample_;
};

struct Config {
  bool vtpipe;
  vtp::dds::Transport transport;
  Payload payload;
};

std::unique_ptr<Link> MakeLink(const Config& c, int domain, bool parent, Receive receive) {
  const std::string ping = "bench/ping", pong = "bench/pong";
  const std::string& out = parent ? ping : pong;
  const std::string& in = parent ? pong : ping;
  if (c.vtpipe) return std::make_unique<VtpLink>(domain, c.transport, out, in, std::move(receive));
  return std::make_unique<RawLink>(domain, c.transport, out, in, std::move(receive));
}

// --- Child: echo ---------------------------------------------------------------------------

// Echoes every ping during the latency phase; in the throughput phase (first byte of
// the sample... no: the sample count) acks the last sample of each window with a pong.
[[noreturn]] void RunChild(const Config& c, int domain) {
  Codec codec(c.payload);
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<Bytes> pending;
  std::uint64_t received = 0;
  bool bad = false;
  auto link = MakeLink(c, domain, false, [&](std::span<const std::uint8_t> b) {
    if (c.vtpipe && !codec.Decode(b)) bad = true;
    std::lock_guard<std::mutex> lock(mutex);
    ++received;
    // Pings (the first kPings samples) are echoed; then every kWindow-th sample is acked.
    if (received <= kPings || (received - kPings) % kWindow == 0)
      pending.emplace_back(b.begin(), b.end());
    cv.notify_one();
  });
  link->WaitMatched();
  const std::uint64_t total = kPings + static_cast<std::uint64_t>(kWindow) * kWindows;
  std::uint64_t acked = 0;
  const auto deadline = Clock::now() + 60s;
  while (Clock::now() < deadline) {
    std::vector<Bytes> batch;
    {
      std::unique_lock<std::mutex> lock(mutex);
      cv.wait_for(lock, 100ms, [&] { return !pending.empty(); });
      batch.swap(pending);
      acked = received;
    }
    for (const Bytes& b : batch) link->Send(b);
    if (acked >= total && batch.empty()) break;
  }
  std::this_thread::sleep_for(200ms);  // let the last acks go out
  link.reset();
  std::_Exit(bad ? 3 : 0);
}

// --- Parent: measure -----------------------------------------------------------------------

struct Result {
  double p50_us = 0;
  double p99_us = 0;
  double samples_per_s = 0;
  std::size_t bytes = 0;
  bool ok = false;
};

Result RunParent(const Config& c, int domain) {
  Result r;
  Codec codec(c.payload);
  const Bytes fixed = SerializedOnce(c.payload);
  r.bytes = fixed.size();
  std::mutex mutex;
  std::condition_variable cv;
  std::uint64_t replies = 0;
  bool bad = false;
  auto link = MakeLink(c, domain, true, [&](std::span<const std::uint8_t> b) {
    if (c.vtpipe && !codec.Decode(b)) bad = true;
    std::lock_guard<std::mutex> lock(mutex);
    ++replies;
    cv.notify_one();
  });
  if (!link->WaitMatched()) return r;
  std::this_thread::sleep_for(100ms);
  auto send = [&](std::uint32_t seq) {
    if (c.vtpipe) {
      link->Send(codec.Encode(seq));
    } else {
      link->Send(fixed);
    }
  };
  auto wait_replies = [&](std::uint64_t n) {
    std::unique_lock<std::mutex> lock(mutex);
    return cv.wait_for(lock, 5s, [&] { return replies >= n; });
  };

  std::vector<double> one_way_us;
  one_way_us.reserve(kPings);
  for (int i = 0; i < kPings; ++i) {
    const auto t0 = Clock::now();
    send(static_cast<std::uint32_t>(i));
    if (!wait_replies(static_cast<std::uint64_t>(i) + 1)) return r;
    const auto t1 = Clock::now();
    one_way_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / 2);
  }
  std::sort(one_way_us.begin(), one_way_us.end());
  r.p50_us = one_way_us[one_way_us.size() / 2];
  r.p99_us = one_way_us[one_way_us.size() * 99 / 100];

  const auto t0 = Clock::now();
  for (int w = 0; w < kWindows; ++w) {
    for (int i = 0; i < kWindow; ++i) send(static_cast<std::uint32_t>(kPings + w * kWindow + i));
    if (!wait_replies(static_cast<std::uint64_t>(kPings) + w + 1)) return r;
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.samples_per_s = kWindow * kWindows / s;
  r.ok = !bad;
  return r;
}

// Both sides run in children forked from this process, which never starts Fast DDS
// itself: a fork after Fast DDS threads exist would copy its locked state into the child.
// A configuration that has not finished within 60 s is killed and reported as failed.
Result Run(const Config& c, int domain) {
  std::fflush(stdout);
  int fds[2];
  if (::pipe(fds) != 0) return {};
  const pid_t echo = ::fork();
  if (echo == 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    RunChild(c, domain);
  }
  const pid_t measure = ::fork();
  if (measure == 0) {
    ::close(fds[0]);
    const Result r = RunParent(c, domain);
    const ssize_t n = ::write(fds[1], &r, sizeof r);
    std::_Exit(n == static_cast<ssize_t>(sizeof r) ? 0 : 4);
  }
  ::close(fds[1]);
  Result r;
  const ssize_t n = ::read(fds[0], &r, sizeof r);  // EOF (0) if the child died
  ::close(fds[0]);
  if (n != static_cast<ssize_t>(sizeof r)) r = Result{};
  bool ok = r.ok;
  for (pid_t child : {measure, echo}) {
    int status = 0;
    const auto deadline = Clock::now() + 60s;
    while (::waitpid(child, &status, WNOHANG) == 0) {
      if (Clock::now() > deadline) {
        ::kill(child, SIGKILL);
        ::waitpid(child, &status, 0);
        break;
      }
      std::this_thread::sleep_for(10ms);
    }
    ok = ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  }
  r.ok = ok;
  return r;
}

constexpr int kRepetitions = 5;

/// Field-wise medians of `runs` (ok only if every run was).
Result Median(std::vector<Result> runs) {
  Result m = runs.front();
  const auto median_of = [&runs](auto field) {
    std::vector<double> v;
    for (const Result& r : runs) v.push_back(r.*field);
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  m.p50_us = median_of(&Result::p50_us);
  m.p99_us = median_of(&Result::p99_us);
  m.samples_per_s = median_of(&Result::samples_per_s);
  for (const Result& r : runs) m.ok = m.ok && r.ok;
  return m;
}

}  // namespace

int main() {
  int domain = static_cast<int>(::getpid() % 100) + 100;
  std::printf("dds_bench: publisher and subscriber in two processes; one-way latency = RTT/2\n");
  std::printf("%-10s %-4s %6s | %9s %9s %10s | %9s %9s %10s | %6s %6s %6s\n", "payload", "tr",
              "bytes", "raw p50", "raw p99", "raw /s", "vtp p50", "vtp p99", "vtp /s", "p50 x",
              "p99 x", "thr x");
  bool all_ok = true;
  for (Payload payload : {Payload::kContactSet, Payload::kTwist}) {
    for (vtp::dds::Transport transport : {vtp::dds::Transport::kShm, vtp::dds::Transport::kUdp}) {
      // Interleaved repetitions, medians: on a shared machine one run of either side can
      // swing several times; alternating puts both under the same conditions.
      std::vector<Result> raws, vtps;
      for (int rep = 0; rep < kRepetitions; ++rep) {
        raws.push_back(Run({false, transport, payload}, domain++));
        vtps.push_back(Run({true, transport, payload}, domain++));
      }
      const Result raw = Median(raws);
      const Result vtp = Median(vtps);
      all_ok = all_ok && raw.ok && vtp.ok;
      std::printf(
          "%-10s %-4s %6zu | %8.1fus %8.1fus %10.0f | %8.1fus %8.1fus %10.0f | %6.2f %6.2f "
          "%6.2f%s\n",
          payload == Payload::kContactSet ? "ContactSet" : "Twist",
          transport == vtp::dds::Transport::kShm ? "shm" : "udp", vtp.bytes, raw.p50_us, raw.p99_us,
          raw.samples_per_s, vtp.p50_us, vtp.p99_us, vtp.samples_per_s, vtp.p50_us / raw.p50_us,
          vtp.p99_us / raw.p99_us, vtp.samples_per_s / raw.samples_per_s,
          raw.ok && vtp.ok ? "" : "  (FAILED)");
      std::fflush(stdout);
    }
  }
  std::printf("goals: latency x <= 1.2, throughput x >= 0.9\n");
  return all_ok ? 0 : 1;
}
