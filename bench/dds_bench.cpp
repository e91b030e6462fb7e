// dds_bench: vtpipe's DDS path against a raw Fast DDS publisher/subscriber of the same
// bytes, between two PROCESSES (fork), over shared memory and over UDP (loopback).
//
//   vtpipe: a graph publisher (a feeder stage's port -> edge -> the DdsPublish stage:
//           the wire type's encoding, for ContactSet and Twist the hand-written codec,
//           straight into the DDS payload, DataWriter) ... BytesReader -> the wire
//           type's EmitParsed (decode with FromProto's checks onto a port) on the listener
//           thread (DdsSubscribe itself only copies the octets there and parses in its
//           Process; --handoff measures that hand-off to a graph thread)
//   raw:    the same bytes, serialized once up front, through a DataWriter/DataReader of
//           a minimal sequence<octet> TopicDataType written here, no parsing: what a
//           user would write to move opaque bytes with Fast DDS.
//
// Latency: ping-pong. The echo process answers from its listener thread: raw writes back
// the sample it took; vtpipe decodes it into the in-process struct and publishes that
// through its own DdsPublish (a subscribe -> publish relay), so each one-way trip
// (= round trip / 2) pays one encode and one decode. p50 and p99 over kPings, taken in
// kBlock-ping turns that alternate between the sides.
// Throughput: windows of kWindow samples sent back to back; the echo process decodes
// every sample and acks the last of each window. Windows alternate raw / vtpipe (the
// side that goes first alternates too); the first kWarmupPairs pairs are discarded, then
// each of kPairs adjacent pairs gives a ratio raw window time / vtpipe window time, and
// the run's throughput ratio is the MEDIAN of those: a time slice lost to other load
// hits one window of one pair, not a side's total. The samples/s columns are kWindow /
// the median window time of each side.
// Both sides: reliable, transient local, keep last 64, data sharing off (every sample
// crosses the chosen transport), listeners, and ONE participant per process: the raw
// endpoints (its own publisher, subscriber, topics, type) live on vtpipe's participant,
// so the same transport threads receive both sides' samples and the scheduler places
// them alike. With a participant each (--own-participants), where each side's receive
// thread ran relative to the sender was settled once per run and differed between the
// sides: an A/A run (--raw-vs-raw, both sides raw) then gave ratios of 0.73-2.19 between
// identical sides, and 0.99-1.03 with one participant and pair medians. Payloads: a
// ContactSet with 8 contacts (~1 KB) and a Twist (~100 B).
//
// Each configuration runs --reps times (default 5), each run in fresh processes on a
// fresh domain. The table gives medians over runs of each side's numbers and the median
// [min-max] over runs of the per-run ratios vtpipe / raw. Goals: latency ratio <= 1.2,
// throughput ratio >= 0.9.
//
//   dds_bench [--reps N] [--only ContactSet/shm] [--side raw|vtp] [--profile] [--codec]
//             [--pairs] [--own-participants] [--handoff] [--pin] [--vtp-bytes] [--raw-vs-raw]
//
// --codec lives in dds_bench_codec.cpp; the payloads and port owner in dds_bench_payloads.h.
// --profile prints, from every process, the mean wall time per call of the bench's calls
// into each side, and per side the thread CPU time per window sample of the sender and
// of the echo's receive thread and on which CPU they ran. --codec times vtpipe's
// per-sample CPU steps without DDS (fastest of 10 blocks). --pairs prints each run's
// pair-ratio quartiles and the old total-time estimate. --pin puts the sender on CPU 0
// and the echo's receive thread on CPU 1 (the same threads serve both sides).
// --vtp-bytes replaces vtpipe's side by BytesWriter / BytesReader of the same bytes
// (vtpipe's DDS layer without codec or ports); --raw-vs-raw by a second raw side.

#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <google/protobuf/message_lite.h>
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

#include "bench/allocation_count.h"
#include "bench/dds_bench_codec.h"
#include "bench/dds_bench_payloads.h"
#include "dds/bytes_reader.h"
#include "dds/bytes_writer.h"
#include "dds/octet_topic_type.h"
#include "dds/participant.h"
#include "dds/participant_cache.h"
#include "dds/qos_profile.h"
#include "pipeline/clock.h"
#include "pipeline/stage.h"
#include "schemas/fusion_convert.h"
#include "schemas/tactile_convert.h"
#include "stages/dds/dds_publish.h"
#include "stages/fusion/fusion_types.h"
#include "stages/tactile/tactile_frame.h"
#include "wire/proto_wire_type.h"
#include "wire/wire_type.h"

namespace {

using dds_bench::BenchClock;
using dds_bench::MakePayload;
using dds_bench::PortOwner;
namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using Bytes = std::vector<std::uint8_t>;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr int kPings = 2000;
constexpr int kWindow = 32;
constexpr int kWarmupPairs = 20;  // throughput window pairs run first and discarded
constexpr int kPairs = 600;       // measured throughput window pairs
constexpr int kDepth = 64;

bool g_profile = false;
bool g_handoff = false;  // --handoff: vtpipe parses on a graph thread (see VtpLink)
bool g_pin = false;      // --pin: sender on CPU 0, the echo's receive thread on CPU 1

/// Pins the calling thread to `cpu` (--pin); both sides' threads are the same ones.
void PinThisThread(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  (void)::sched_setaffinity(0, sizeof set, &set);
}

// --- Payloads ----------------------------------------------------------------------------

enum class Payload { kContactSet, kTwist };

const char* PayloadName(Payload p) { return p == Payload::kContactSet ? "ContactSet" : "Twist"; }

/// The bytes vtpipe puts on the wire for the payload, as the raw side sends them: the
/// wire type's serialization of one message read off an edge (no DDS involved).
template <class T>
Bytes SerializedOnce() {
  PortOwner feeder("feeder", BenchClock()), sink("publish", BenchClock());
  vtp::OutputPort<T> out(feeder, "out");
  vtp::InputPort<T> in(sink, "in");
  const auto edge = vtp::ConnectPorts(out, in, 4, vtp::Overflow::kBlock);
  out.Emit(MakePayload<T>(), BenchClock().NowNs());
  std::string bytes;
  vtp::io::WireEnvelope envelope;
  vtp::io::FindWireType(T::kTypeName)->ReadSerialized(in, "feeder.out", "", bytes, envelope);
  return Bytes(bytes.begin(), bytes.end());
}

/// Mean nanoseconds per call of one timed step (--profile).
struct StepTimer {
  std::int64_t total_ns = 0;
  std::int64_t calls = 0;
  template <class F>
  void Time(F&& f) {
    if (!g_profile) {
      f();
      return;
    }
    const auto t0 = Clock::now();
    f();
    total_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count();
    ++calls;
  }
  double MeanUs() const { return calls ? total_ns / 1e3 / static_cast<double>(calls) : 0.0; }
};

// --- Links: send one way, receive the other way ------------------------------------------

/// Called on the listener thread once per received (and, for vtpipe, decoded) sample.
using OnSample = std::function<void()>;

class Link {
 public:
  virtual ~Link() = default;
  /// A new sample (parent).
  virtual void SendNew(std::uint32_t seq) = 0;
  /// Sends back the sample just received; only from inside OnSample (echo process).
  virtual void EchoLast() = 0;
  virtual bool WaitMatched() = 0;
  virtual bool bad() const = 0;
  /// The --profile line of this process.
  virtual void PrintProfile(const char* who) const = 0;
};

/// vtpipe: feeder port -> DdsPublish (publishing), BytesReader -> EmitParsed onto a port
/// (subscribing), on the process's shared participant, as a graph does.
template <class T>
class VtpLink final : public Link {
 public:
  VtpLink(int domain, vtp::dds::Transport transport, const std::string& out, const std::string& in,
          OnSample on_sample)
      : wire_(*vtp::io::FindWireType(T::kTypeName)),
        on_sample_(std::move(on_sample)),
        participant_(vtp::dds::SharedParticipant({.domain_id = domain, .transport = transport})),
        publish_(PublishParams(domain, transport, out)) {
    publish_.set_name("publish:" + out);
    publish_.set_clock(&BenchClock());
    publish_edge_ = vtp::ConnectPorts(feeder_out_, publish_.in(), 4, vtp::Overflow::kBlock);
    decoded_edge_ = vtp::ConnectPorts(decoded_out_, decoded_in_, 4, vtp::Overflow::kBlock);
    publish_.Start();
    if (g_handoff) graph_thread_ = std::thread([this] { GraphThread(); });
    reader_ = std::make_unique<vtp::dds::BytesReader>(
        *participant_, in, wire_.dds_type_name(), vtp::dds::QosProfileByName("state", kDepth),
        [this](std::span<const std::uint8_t> b, const vtp::dds::SampleMeta&) {
          if (g_handoff) {
            Queue(b);
          } else {
            Receive(b);
          }
        });
  }
  ~VtpLink() override {
    reader_.reset();
    if (graph_thread_.joinable()) {
      {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        stop_ = true;
      }
      queue_changed_.notify_one();
      graph_thread_.join();
    }
    publish_.Stop();
  }

  void SendNew(std::uint32_t seq) override {
    send_.Time([&] {
      SetSeq(seq);
      feeder_out_.Emit(payload_, BenchClock().NowNs());
      publish_.Process();
    });
  }
  void EchoLast() override {
    echo_.Time([&] {
      feeder_out_.Emit(last_.payload, last_.origin_ns);
      publish_.Process();
    });
  }
  bool WaitMatched() override {
    const auto deadline = Clock::now() + 10s;
    while (publish_.matched_readers() < 1 && Clock::now() < deadline)
      std::this_thread::sleep_for(2ms);
    return publish_.matched_readers() >= 1 && reader_->WaitForWriters(1, 10s);
  }
  bool bad() const override { return bad_ || publish_.write_failures() > 0; }
  void PrintProfile(const char* who) const override {
    std::fprintf(stderr,
                 "  [%s vtp] send (emit+DdsPublish) %.2f us x%lld | echo %.2f us x%lld | "
                 "receive (decode+emit) %.2f us x%lld\n",
                 who, send_.MeanUs(), static_cast<long long>(send_.calls), echo_.MeanUs(),
                 static_cast<long long>(echo_.calls), receive_.MeanUs(),
                 static_cast<long long>(receive_.calls));
  }

 private:
  static vtp::io::DdsPublishParams PublishParams(int domain, vtp::dds::Transport transport,
                                                 const std::string& topic) {
    vtp::io::DdsPublishParams p;
    p.topic = topic;
    p.type = std::string(T::kTypeName);
    p.qos = "state";
    p.depth = kDepth;
    p.domain_id = domain;
    p.transport = std::string(vtp::dds::TransportName(transport));
    return p;
  }
  void SetSeq(std::uint32_t seq) {
    // A field that changes per sample, so nothing can be cached across samples.
    if constexpr (std::is_same_v<T, vtp::ContactSet>) {
      payload_.contacts[0].id = static_cast<std::int32_t>(seq);
    } else {
      payload_.linear_m_s.x() = 1e-6 * seq;
    }
  }
  void Receive(std::span<const std::uint8_t> b) {
    receive_.Time([&] {
      const std::string_view bytes(reinterpret_cast<const char*>(b.data()), b.size());
      if (!wire_.EmitParsed(decoded_out_, bytes, envelope_) || !decoded_in_.Read(last_))
        bad_ = true;
    });
    on_sample_();
  }
  // --handoff: the listener only queues a copy of the octets, as DdsSubscribe::OnSample
  // does, and a thread of the link's own (the graph's) parses, emits and runs on_sample.
  void Queue(std::span<const std::uint8_t> b) {
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      Bytes buffer;
      if (!spare_.empty()) {
        buffer = std::move(spare_.back());
        spare_.pop_back();
      }
      buffer.assign(b.begin(), b.end());
      pending_.push_back(std::move(buffer));
    }
    queue_changed_.notify_one();
  }
  void GraphThread() {
    std::vector<Bytes> batch;
    std::unique_lock<std::mutex> lock(queue_mutex_);
    for (;;) {
      queue_changed_.wait(lock, [&] { return stop_ || !pending_.empty(); });
      if (pending_.empty()) return;
      std::swap(batch, pending_);
      lock.unlock();
      for (const Bytes& b : batch) Receive(b);
      lock.lock();
      for (Bytes& b : batch) spare_.push_back(std::move(b));
      batch.clear();
    }
  }

  const vtp::io::WireType& wire_;
  OnSample on_sample_;
  T payload_ = MakePayload<T>();
  PortOwner feeder_{"feeder", BenchClock()};
  PortOwner subscriber_{"subscribe", BenchClock()};
  vtp::OutputPort<T> feeder_out_{feeder_, "out"};
  vtp::OutputPort<T> decoded_out_{subscriber_, "out"};
  vtp::InputPort<T> decoded_in_{feeder_, "in"};
  vtp::Message<T> last_;
  vtp::io::WireEnvelope envelope_;
  std::shared_ptr<vtp::dds::Participant> participant_;  // outlives publish_ and reader_
  vtp::io::DdsPublish publish_;
  std::unique_ptr<vtp::EdgeBase> publish_edge_, decoded_edge_;
  std::unique_ptr<vtp::dds::BytesReader> reader_;
  bool bad_ = false;
  StepTimer send_, echo_, receive_;
  std::mutex queue_mutex_;
  std::condition_variable queue_changed_;
  std::vector<Bytes> pending_, spare_;  // guarded by queue_mutex_
  bool stop_ = false;                   // guarded by queue_mutex_
  std::thread graph_thread_;
};

/// --vtp-bytes: vtpipe's DDS layer alone (BytesWriter / BytesReader of the bytes
/// serialized once, no ToProto, parse or ports), to tell that layer's cost from the
/// codec's.
class BytesLink final : public Link {
 public:
  BytesLink(int domain, vtp::dds::Transport transport, const std::string& out,
            const std::string& in, const std::string& type, Bytes bytes, OnSample on_sample)
      : on_sample_(std::move(on_sample)),
        bytes_(std::move(bytes)),
        participant_(vtp::dds::SharedParticipant({.domain_id = domain, .transport = transport})),
        writer_(*participant_, out, type, vtp::dds::QosProfileByName("state", kDepth)),
        reader_(*participant_, in, type, vtp::dds::QosProfileByName("state", kDepth),
                [this](std::span<const std::uint8_t> b, const vtp::dds::SampleMeta&) {
                  last_.assign(b.begin(), b.end());
                  on_sample_();
                }) {}
  ~BytesLink() override { writer_.WaitForAcknowledgments(2s); }
  void SendNew(std::uint32_t /*seq*/) override { failed_ = !writer_.Write(bytes_) || failed_; }
  void EchoLast() override { failed_ = !writer_.Write(last_) || failed_; }
  bool WaitMatched() override {
    return writer_.WaitForReaders(1, 10s) && reader_.WaitForWriters(1, 10s);
  }
  bool bad() const override { return failed_; }
  void PrintProfile(const char*) const override {}

 private:
  OnSample on_sample_;
  Bytes bytes_, last_;
  std::shared_ptr<vtp::dds::Participant> participant_;
  vtp::dds::BytesWriter writer_;
  vtp::dds::BytesReader reader_;
  bool failed_ = false;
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
  /// On `shared` (vtpipe's participant of this process: same transport threads) when
  /// given, else on a participant of its own on `domain`, made here with the same QoS.
  RawLink(std::shared_ptr<vtp::dds::Participant> shared, int domain, vtp::dds::Transport transport,
          const std::string& out, const std::string& in, Bytes bytes, OnSample on_sample)
      : on_sample_(std::move(on_sample)), shared_(std::move(shared)) {
    send_sample_.bytes = std::move(bytes);
    if (shared_) {
      participant_ = shared_->native();
    } else {
      fdds::DomainParticipantQos pqos = fdds::PARTICIPANT_QOS_DEFAULT;
      pqos.transport().use_builtin_transports = false;
      if (transport == vtp::dds::Transport::kShm) {
        pqos.transport().user_transports.push_back(
            std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
      } else {
        pqos.transport().user_transports.push_back(
            std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
      }
      participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
          static_cast<fdds::DomainId_t>(domain), pqos);
    }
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
    writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    publisher_->delete_datawriter(writer_);
    subscriber_->delete_datareader(reader_);
    participant_->delete_publisher(publisher_);
    participant_->delete_subscriber(subscriber_);
    participant_->delete_topic(out_topic_);
    participant_->delete_topic(in_topic_);
    if (!shared_) fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  void SendNew(std::uint32_t /*seq*/) override {
    send_.Time([&] { writer_->write(&send_sample_); });
  }
  void EchoLast() override {
    echo_.Time([&] { writer_->write(&take_sample_); });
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
  bool bad() const override { return false; }
  void PrintProfile(const char* who) const override {
    std::fprintf(stderr,
                 "  [%s raw] send (write) %.2f us x%lld | echo %.2f us x%lld | "
                 "receive (take) %.2f us x%lld\n",
                 who, send_.MeanUs(), static_cast<long long>(send_.calls), echo_.MeanUs(),
                 static_cast<long long>(echo_.calls), receive_.MeanUs(),
                 static_cast<long long>(receive_.calls));
  }

 private:
  void on_data_available(fdds::DataReader* reader) override {
    for (;;) {
      fdds::SampleInfo info;
      bool taken = false;
      receive_.Time([&] {
        taken = reader->take_next_sample(&take_sample_, &info) == ReturnCode_t::RETCODE_OK;
      });
      if (!taken) return;
      if (info.valid_data) on_sample_();
    }
  }

  OnSample on_sample_;
  std::shared_ptr<vtp::dds::Participant> shared_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::Topic* out_topic_ = nullptr;
  fdds::Topic* in_topic_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  RawSample send_sample_;
  RawSample take_sample_;
  StepTimer send_, echo_, receive_;
};

// --- Runs --------------------------------------------------------------------------------

enum Side { kRaw = 0, kVtp = 1, kSides = 2 };

struct Config {
  vtp::dds::Transport transport;
  Payload payload;
  bool sides[kSides] = {true, true};
  bool own_participants = false;  // --own-participants: raw on a participant of its own
  bool raw_vs_raw = false;        // --raw-vs-raw: the vtp side is a second raw side (A/A)
  bool vtp_bytes = false;         // --vtp-bytes: the vtp side is BytesLink
  std::string Name() const {
    return std::string(PayloadName(payload)) + "/" +
           std::string(vtp::dds::TransportName(transport));
  }
};

// Per side: warm-up pings, measured pings, then the throughput windows (warm-up pairs
// first, discarded).
constexpr int kWarmup = 200;
constexpr int kBlock = 50;  // pings per turn before the other side's turn
constexpr int kWindows = kWarmupPairs + kPairs;
constexpr std::uint64_t kTotalSamples =
    kWarmup + kPings + static_cast<std::uint64_t>(kWindow) * kWindows;

/// A side's link; the two sides live in the same processes and take turns, so both meet
/// the same load on the machine. Both use vtpipe's participant of the process (the raw
/// side makes its own publisher, subscriber, topics and endpoints on it), so the same
/// transport threads receive both sides' samples; --own-participants gives raw a
/// participant of its own on `domain + 1`.
std::unique_ptr<Link> MakeLink(const Config& c, int side, int domain, bool parent,
                               OnSample on_sample) {
  const std::string prefix = side == kVtp ? "bench/vtp/" : "bench/raw/";
  const std::string ping = prefix + "ping", pong = prefix + "pong";
  const std::string& out = parent ? ping : pong;
  const std::string& in = parent ? pong : ping;
  const bool contacts = c.payload == Payload::kContactSet;
  Bytes bytes = contacts ? SerializedOnce<vtp::ContactSet>() : SerializedOnce<vtp::Twist>();
  if (side == kVtp && c.vtp_bytes) {
    const std::string type = contacts ? "vtp::ContactSet" : "vtp::Twist";
    return std::make_unique<BytesLink>(domain, c.transport, out, in, type, std::move(bytes),
                                       on_sample);
  }
  if (side == kVtp && contacts && !c.raw_vs_raw)
    return std::make_unique<VtpLink<vtp::ContactSet>>(domain, c.transport, out, in, on_sample);
  if (side == kVtp && !c.raw_vs_raw)
    return std::make_unique<VtpLink<vtp::Twist>>(domain, c.transport, out, in, on_sample);
  std::shared_ptr<vtp::dds::Participant> shared;
  if (!c.own_participants)
    shared = vtp::dds::SharedParticipant({.domain_id = domain, .transport = c.transport});
  return std::make_unique<RawLink>(std::move(shared), domain + 1, c.transport, out, in,
                                   std::move(bytes), on_sample);
}

/// On which of the first two CPUs a thread runs, counted per side (--profile).
struct CpuCount {
  std::atomic<std::uint64_t> on[2] = {0, 0};
  void Note() { ++on[::sched_getcpu() == 0 ? 0 : 1]; }
  double FirstShare() const {
    const double n = static_cast<double>(on[0] + on[1]);
    return n > 0 ? static_cast<double>(on[0]) / n : 0.0;
  }
};

/// CPU time of the calling thread (not wall time: load on the machine does not count).
double ThreadCpuUs() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) / 1e3;
}

/// CPU time a thread spends per sample, over spans of samples (--profile).
struct CpuPerSample {
  double start_us = 0, total_us = 0, samples = 0;
  void Begin() { start_us = ThreadCpuUs(); }
  void End(int n) {
    total_us += ThreadCpuUs() - start_us;
    samples += n;
  }
  double Us() const { return samples > 0 ? total_us / samples : 0.0; }
};

// --- Echo process ------------------------------------------------------------------------

// Per side: echoes every ping (warm-up and measured), then acks the last sample of each
// throughput window, from the listener thread; exits once everything arrived.
[[noreturn]] void RunChild(const Config& c, int domain) {
  std::mutex mutex;
  std::condition_variable cv;
  std::atomic<std::uint64_t> received[kSides] = {0, 0};
  std::atomic<Link*> links[kSides] = {nullptr, nullptr};
  std::unique_ptr<Link> owned[kSides];
  CpuCount cpu[kSides];
  CpuPerSample receive_cpu[kSides];
  constexpr std::uint64_t kPingsPerSide = kWarmup + kPings;
  for (int side = 0; side < kSides; ++side) {
    if (!c.sides[side]) continue;
    owned[side] = MakeLink(c, side, domain, false, [&, side] {
      const std::uint64_t n = received[side].fetch_add(1) + 1;
      static thread_local bool pinned = false;
      if (g_pin && !pinned) {
        PinThisThread(1);
        pinned = true;
      }
      if (g_profile && n > kPingsPerSide) {
        cpu[side].Note();
        // Samples 2..kWindow of each window: the receive thread's CPU time between them.
        const std::uint64_t k = (n - kPingsPerSide - 1) % kWindow;
        if (k == 0) receive_cpu[side].Begin();
        if (k == kWindow - 1) receive_cpu[side].End(kWindow - 1);
      }
      Link* link = links[side].load();
      if (link != nullptr && (n <= kPingsPerSide || (n - kPingsPerSide) % kWindow == 0))
        link->EchoLast();
      if (n == kTotalSamples) {
        std::lock_guard<std::mutex> lock(mutex);
        cv.notify_one();
      }
    });
    links[side].store(owned[side].get());
  }
  for (const auto& link : owned) {
    if (link) link->WaitMatched();
  }
  const auto done = [&] {
    for (int side = 0; side < kSides; ++side) {
      if (c.sides[side] && received[side].load() < kTotalSamples) return false;
    }
    return true;
  };
  {
    std::unique_lock<std::mutex> lock(mutex);
    cv.wait_for(lock, 60s, done);
  }
  bool bad = false;
  for (int side = 0; side < kSides; ++side) {
    if (!owned[side]) continue;
    bad = bad || owned[side]->bad();
    if (!g_profile) continue;
    owned[side]->PrintProfile("echo");
    std::fprintf(stderr,
                 "  [echo %s] receive thread on cpu 0 in %.0f%% of window samples, "
                 "%.2f us CPU per sample\n",
                 side == kRaw ? "raw" : "vtp", 100 * cpu[side].FirstShare(),
                 receive_cpu[side].Us());
  }
  for (auto& link : owned) link.reset();  // each waits for its last acks (reliable)
  std::_Exit(bad ? 3 : 0);
}

// --- Measuring process -------------------------------------------------------------------

struct Result {
  double p50_us = 0;
  double p99_us = 0;
  double samples_per_s = 0;           // kWindow / median window time
  double allocations_per_sample = 0;  // measuring process, throughput phase (--profile)
};

struct RunResult {
  Result sides[kSides];
  double thr_ratio = 0;      // median over window pairs of raw time / vtp time
  double thr_ratio_p25 = 0;  // their quartiles (how much the pairs scatter)
  double thr_ratio_p75 = 0;
  double thr_ratio_totals = 0;  // the old estimate: total raw time / total vtp time
  bool ok = false;
};

/// One side seen from the measuring process: its link and its reply count.
struct MeasuredSide {
  std::unique_ptr<Link> link;
  std::uint64_t replies = 0;  // guarded by the mutex of RunParent
  std::uint32_t seq = 0;
  std::vector<double> one_way_us;
  std::vector<double> window_s;  // measured windows (after the warm-up pairs), in order
  std::uint64_t window_allocations = 0;
};

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

RunResult RunParent(const Config& c, int domain) {
  RunResult r;
  std::mutex mutex;
  std::condition_variable cv;
  MeasuredSide sides[kSides];
  std::vector<int> active;
  for (int side = 0; side < kSides; ++side) {
    if (!c.sides[side]) continue;
    active.push_back(side);
    sides[side].link = MakeLink(c, side, domain, true, [&, side] {
      std::lock_guard<std::mutex> lock(mutex);
      ++sides[side].replies;
      cv.notify_one();
    });
  }
  for (int side : active) {
    if (!sides[side].link->WaitMatched()) return r;
  }
  std::this_thread::sleep_for(100ms);
  if (g_pin) PinThisThread(0);  // after Fast DDS made its threads, which would inherit it
  // Sends n samples on `side`, then waits until its reply count reaches `replies`.
  const auto send_and_wait = [&](MeasuredSide& s, int n, std::uint64_t replies) {
    for (int i = 0; i < n; ++i) s.link->SendNew(s.seq++);
    std::unique_lock<std::mutex> lock(mutex);
    return cv.wait_for(lock, 5s, [&] { return s.replies >= replies; });
  };
  const auto ping = [&](MeasuredSide& s, bool record) {
    const auto t0 = Clock::now();
    if (!send_and_wait(s, 1, s.replies + 1)) return false;
    const auto t1 = Clock::now();
    if (record)
      s.one_way_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / 2);
    return true;
  };
  // Turns alternate between the sides; the side that goes first alternates too.
  const auto turn_order = [&](int turn) {
    std::vector<int> order = active;
    if (turn % 2 == 1) std::reverse(order.begin(), order.end());
    return order;
  };

  for (int turn = 0; turn < kWarmup / kBlock; ++turn) {
    for (int side : turn_order(turn)) {
      for (int i = 0; i < kBlock; ++i) {
        if (!ping(sides[side], false)) return r;
      }
    }
  }
  for (int side : active) sides[side].one_way_us.reserve(kPings);
  for (int turn = 0; turn < kPings / kBlock; ++turn) {
    for (int side : turn_order(turn)) {
      for (int i = 0; i < kBlock; ++i) {
        if (!ping(sides[side], true)) return r;
      }
    }
  }
  CpuCount cpu[kSides];
  CpuPerSample send_cpu[kSides];
  for (int side : active) sides[side].window_s.reserve(kPairs);
  for (int w = 0; w < kWindows; ++w) {
    for (int side : turn_order(w)) {
      MeasuredSide& s = sides[side];
      if (g_profile) {
        cpu[side].Note();
        send_cpu[side].Begin();
      }
      const std::uint64_t allocations = AllocationCount();
      const auto t0 = Clock::now();
      if (!send_and_wait(s, kWindow, s.replies + 1)) return r;
      if (g_profile) send_cpu[side].End(kWindow);
      const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      if (w < kWarmupPairs) continue;
      s.window_s.push_back(seconds);
      s.window_allocations += AllocationCount() - allocations;
    }
  }

  r.ok = true;
  for (int side : active) {
    MeasuredSide& s = sides[side];
    std::sort(s.one_way_us.begin(), s.one_way_us.end());
    Result& out = r.sides[side];
    out.p50_us = s.one_way_us[s.one_way_us.size() / 2];
    out.p99_us = s.one_way_us[s.one_way_us.size() * 99 / 100];
    out.samples_per_s = kWindow / Quantile(s.window_s, 0.5);
    out.allocations_per_sample =
        static_cast<double>(s.window_allocations) / (kWindow * static_cast<double>(kPairs));
    r.ok = r.ok && !s.link->bad();
    if (!g_profile) continue;
    s.link->PrintProfile("measure");
    std::fprintf(stderr,
                 "  [measure %s] sending thread on cpu 0 in %.0f%% of windows, %.2f us CPU per "
                 "sample\n",
                 side == kRaw ? "raw" : "vtp", 100 * cpu[side].FirstShare(), send_cpu[side].Us());
  }
  if (active.size() == kSides) {
    // Pair w: the two sides' windows w, run back to back (the order alternates).
    const std::vector<double>&raw = sides[kRaw].window_s, &vtp = sides[kVtp].window_s;
    std::vector<double> ratios(raw.size());
    double raw_total = 0, vtp_total = 0;
    for (std::size_t w = 0; w < raw.size(); ++w) {
      ratios[w] = raw[w] / vtp[w];
      raw_total += raw[w];
      vtp_total += vtp[w];
    }
    r.thr_ratio = Quantile(ratios, 0.5);
    r.thr_ratio_p25 = Quantile(ratios, 0.25);
    r.thr_ratio_p75 = Quantile(ratios, 0.75);
    r.thr_ratio_totals = raw_total / vtp_total;
  }
  for (int side : active) sides[side].link.reset();
  return r;
}

// Both processes are forked from this one, which never starts Fast DDS itself: a fork
// after Fast DDS threads exist would copy its locked state into the child. A run that
// has not finished within 60 s is killed and reported as failed.
RunResult Run(const Config& c, int domain) {
  std::fflush(stdout);
  std::fflush(stderr);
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
    const RunResult r = RunParent(c, domain);
    const ssize_t n = ::write(fds[1], &r, sizeof r);
    std::_Exit(n == static_cast<ssize_t>(sizeof r) ? 0 : 4);
  }
  ::close(fds[1]);
  RunResult r;
  const ssize_t n = ::read(fds[0], &r, sizeof r);  // EOF (0) if the child died
  ::close(fds[0]);
  if (n != static_cast<ssize_t>(sizeof r)) r = RunResult{};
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
    r.ok = r.ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  }
  return r;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

/// Median and range of a list of ratios, "1.05 [0.98-1.12]".
std::string RatioText(const std::vector<double>& v) {
  if (v.empty()) return "-";
  char text[48];
  std::snprintf(text, sizeof text, "%.2f [%.2f-%.2f]", Median(v),
                *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end()));
  return text;
}

struct Options {
  int reps = 5;
  std::string only;  // substring of "ContactSet/shm"; empty: all
  std::string side;  // "raw" or "vtp": only that side (profiling); empty: both
  bool codec = false;
  bool own_participants = false;
  bool raw_vs_raw = false;
  bool vtp_bytes = false;
  bool pairs = false;  // print each run's window-pair ratio quartiles and the old estimate
};

Options ParseOptions(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--reps" && has_value) {
      o.reps = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--only" && has_value) {
      o.only = argv[++i];
    } else if (arg == "--side" && has_value &&
               (std::string_view(argv[i + 1]) == "raw" || std::string_view(argv[i + 1]) == "vtp")) {
      o.side = argv[++i];
    } else if (arg == "--profile") {
      g_profile = true;
    } else if (arg == "--codec") {
      o.codec = true;
    } else if (arg == "--own-participants") {
      o.own_participants = true;
    } else if (arg == "--pin") {
      g_pin = true;
    } else if (arg == "--handoff") {
      g_handoff = true;
    } else if (arg == "--vtp-bytes") {
      o.vtp_bytes = true;
    } else if (arg == "--raw-vs-raw") {
      o.raw_vs_raw = true;
    } else if (arg == "--pairs") {
      o.pairs = true;
    } else {
      std::fprintf(stderr,
                   "usage: dds_bench [--reps N] [--only ContactSet/shm] [--side raw|vtp] "
                   "[--profile] [--codec] [--own-participants] [--pairs] [--handoff] [--pin] "
                   "[--raw-vs-raw] [--vtp-bytes]\n");
      std::exit(2);
    }
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = ParseOptions(argc, argv);
  if (options.codec) {
    dds_bench::ProfileCodecs();
    return 0;
  }
  // A fresh pair of domains per run (no stale announcements from the previous run).
  int run_index = 0;
  const auto next_domain = [&] {
    return 100 + 2 * static_cast<int>((::getpid() + run_index++) % 60);
  };
  std::printf(
      "dds_bench: two processes, one participant each, shared by raw and vtpipe, which take "
      "turns (%d-ping blocks; %d-sample throughput windows, %d pairs after %d warm-up pairs); "
      "one-way latency = RTT/2; %d runs in fresh processes.\n"
      "Absolute values: medians over runs (samples/s: window size / median window time). "
      "Ratios vtp/raw: median [min-max] over runs; a run's thr x is the median of its "
      "window-pair ratios.\n",
      kBlock, kWindow, kPairs, kWarmupPairs, options.reps);
  std::printf("%-14s %5s | %8s %8s %8s | %8s %8s %8s | %-17s %-17s %-17s\n", "config", "bytes",
              "raw p50", "raw p99", "raw /s", "vtp p50", "vtp p99", "vtp /s", "p50 x", "p99 x",
              "thr x");
  bool all_ok = true;
  for (Payload payload : {Payload::kContactSet, Payload::kTwist}) {
    for (vtp::dds::Transport transport : {vtp::dds::Transport::kShm, vtp::dds::Transport::kUdp}) {
      Config config{transport, payload};
      if (config.Name().find(options.only) == std::string::npos) continue;
      config.sides[kRaw] = options.side != "vtp";
      config.sides[kVtp] = options.side != "raw";
      config.own_participants = options.own_participants;
      config.raw_vs_raw = options.raw_vs_raw;
      config.vtp_bytes = options.vtp_bytes;
      std::vector<double> values[kSides][4], x_p50, x_p99, x_thr, x_thr_totals;
      bool ok = true;
      for (int rep = 0; rep < options.reps; ++rep) {
        const RunResult run = Run(config, next_domain());
        ok = ok && run.ok;
        if (!run.ok) continue;
        for (int side = 0; side < kSides; ++side) {
          const Result& s = run.sides[side];
          values[side][0].push_back(s.p50_us);
          values[side][1].push_back(s.p99_us);
          values[side][2].push_back(s.samples_per_s);
          values[side][3].push_back(s.allocations_per_sample);
        }
        if (config.sides[kRaw] && config.sides[kVtp]) {
          const Result &raw = run.sides[kRaw], &vtp = run.sides[kVtp];
          x_p50.push_back(vtp.p50_us / raw.p50_us);
          x_p99.push_back(vtp.p99_us / raw.p99_us);
          x_thr.push_back(run.thr_ratio);
          x_thr_totals.push_back(run.thr_ratio_totals);
          if (options.pairs) {
            std::printf("  %s run %d: thr x pairs p25 %.2f p50 %.2f p75 %.2f | totals %.2f\n",
                        config.Name().c_str(), rep, run.thr_ratio_p25, run.thr_ratio,
                        run.thr_ratio_p75, run.thr_ratio_totals);
          }
        }
      }
      all_ok = all_ok && ok;
      const std::size_t bytes = payload == Payload::kContactSet
                                    ? SerializedOnce<vtp::ContactSet>().size()
                                    : SerializedOnce<vtp::Twist>().size();
      std::printf(
          "%-14s %5zu | %6.1fus %6.1fus %8.0f | %6.1fus %6.1fus %8.0f | %-17s %-17s %-17s%s\n",
          config.Name().c_str(), bytes, Median(values[kRaw][0]), Median(values[kRaw][1]),
          Median(values[kRaw][2]), Median(values[kVtp][0]), Median(values[kVtp][1]),
          Median(values[kVtp][2]), RatioText(x_p50).c_str(), RatioText(x_p99).c_str(),
          RatioText(x_thr).c_str(), ok ? "" : "  (FAILED runs)");
      if (options.pairs) {
        std::printf("  %s thr x from total window times (the old estimate): %s\n",
                    config.Name().c_str(), RatioText(x_thr_totals).c_str());
      }
      if (g_profile) {
        std::printf("  allocations per sample in the measuring process: raw %.2f, vtp %.2f\n",
                    Median(values[kRaw][3]), Median(values[kVtp][3]));
      }
      std::fflush(stdout);
    }
  }
  std::printf("goals: p50 x <= 1.2 (latency), thr x >= 0.9 (throughput)\n");
  return all_ok ? 0 : 1;
}
