// dds_bench --codec (see dds_bench_codec.h and dds_bench.cpp's header).

#include "bench/dds_bench_codec.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <google/protobuf/message_lite.h>

#include "bench/dds_bench_payloads.h"
#include "dds/octet_topic_type.h"
#include "schemas/fusion_convert.h"
#include "schemas/tactile_convert.h"
#include "wire/contact_set_wire.h"
#include "wire/proto_wire_type.h"
#include "wire/twist_wire.h"
#include "wire/wire_type.h"

namespace dds_bench {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;
using Clock = std::chrono::steady_clock;

/// Nanoseconds per call of `step`: the mean of the fastest of 10 blocks of n / 10 calls,
/// so that time slices lost to other load on the shared machine do not count.
template <class F>
double NsPer(int n, F&& step) {
  constexpr int kBlocks = 10;
  const int per_block = std::max(1, n / kBlocks);
  double best = 1e300;
  for (int b = 0; b < kBlocks; ++b) {
    const auto t0 = Clock::now();
    for (int i = 0; i < per_block; ++i) step(i);
    best = std::min(best, std::chrono::duration<double, std::nano>(Clock::now() - t0).count());
  }
  return best / per_block;
}

/// Writes a wire type's encoding into a buffer (as DdsPublish's encoder does).
class BenchWireEncoder final : public vtp::dds::OctetEncoder {
 public:
  explicit BenchWireEncoder(const vtp::io::WireEncoding& e) : e_(e) {}
  std::size_t size() const override { return e_.size(); }
  void EncodeTo(std::uint8_t* out) const override { e_.EncodeTo(out); }

 private:
  const vtp::io::WireEncoding& e_;
};

/// The parameters of a type's registered ProtoWireType (wire/wire_types.cpp).
template <class T>
struct WireOf;
template <>
struct WireOf<vtp::ContactSet> {
  using Proto = vtp::v1::ContactSet;
  using Fast = vtp::io::ContactSetWire;
};
template <>
struct WireOf<vtp::Twist> {
  using Proto = vtp::v1::Twist;
  using Fast = vtp::io::TwistWire;
};

template <class T>
void ProfileCodec() {
  constexpr int kN = 100000;
  const vtp::io::WireType& wire = *vtp::io::FindWireType(T::kTypeName);
  using Proto = typename WireOf<T>::Proto;
  // The registered type's class, for ReadMessage (ProtoWireType's, not WireType's).
  const vtp::io::ProtoWireType<T, Proto, typename WireOf<T>::Fast> proto_wire;
  PortOwner feeder("feeder", BenchClock()), publish("publish", BenchClock());
  vtp::OutputPort<T> out(feeder, "out");
  vtp::InputPort<T> in(publish, "in");
  vtp::OutputPort<T> decoded_out(publish, "decoded");
  vtp::InputPort<T> decoded_in(feeder, "decoded");
  const auto edge = vtp::ConnectPorts(out, in, 4, vtp::Overflow::kBlock);
  const auto decoded_edge = vtp::ConnectPorts(decoded_out, decoded_in, 4, vtp::Overflow::kBlock);
  const T payload = MakePayload<T>();
  vtp::io::WireEnvelope envelope;
  const google::protobuf::MessageLite* message = nullptr;

  const double emit_ns = NsPer(kN, [&](int) {
    out.Emit(payload, 0);
    vtp::Message<T> m;
    in.Read(m);
  });
  // vtpipe's send path: the wire type's encoding read off the port (ContactSet and Twist:
  // the hand-written codec measures the payload), written straight into the DDS payload.
  const vtp::io::WireEncoding* encoding = nullptr;
  const double read_encoding_ns = NsPer(kN, [&](int) {
    out.Emit(payload, 0);
    encoding = wire.ReadEncoding(in, "feeder.out", "", envelope);
  });
  vtp::dds::OctetTopicType type(std::string(wire.dds_type_name()));
  SerializedPayload_t dds_payload(1 << 16);
  vtp::dds::OctetSample sample;
  const double encode_ns = NsPer(kN, [&](int) {
    const BenchWireEncoder encoder(*encoding);
    sample.encoder = &encoder;
    type.serialize(&sample, &dds_payload);
  });
  // The generic protobuf path of the same message, for comparison (what every other
  // wire type does, and what ContactSet and Twist did before their codecs).
  const double to_proto_ns = NsPer(kN, [&](int) {
    out.Emit(payload, 0);
    message = proto_wire.ReadMessage(in, "feeder.out", "", envelope);
  });
  const double size_ns = NsPer(kN, [&](int) { (void)message->ByteSizeLong(); });
  vtp::io::internal::ProtoEncoding proto_encoding;
  const double proto_encode_ns = NsPer(kN, [&](int) {
    proto_encoding.Set(*message);  // ByteSizeLong, as ReadEncoding does for types without a codec
    const BenchWireEncoder encoder(proto_encoding);
    sample.encoder = &encoder;
    type.serialize(&sample, &dds_payload);
  });
  sample.encoder = nullptr;
  vtp::dds::OctetSample taken;
  const double take_ns = NsPer(kN, [&](int) { type.deserialize(&dds_payload, &taken); });
  const std::string_view view(reinterpret_cast<const char*>(taken.bytes.data()),
                              taken.bytes.size());
  const double decode_ns = NsPer(kN, [&](int) {
    vtp::Message<T> m;
    wire.EmitParsed(decoded_out, view, envelope);
    decoded_in.Read(m);
  });
  // The generic path's two halves: the protobuf parse (on a reused arena message, as
  // the wire type parses) and FromProto's checks and copy.
  vtp::io::internal::ParseArena<Proto> arena;
  Proto* parsed = nullptr;
  const double parse_ns = NsPer(kN, [&](int) {
    parsed = &arena.Fresh();
    (void)parsed->ParseFromArray(view.data(), static_cast<int>(view.size()));
  });
  T converted;
  const double from_proto_ns = NsPer(kN, [&](int) { (void)vtp::FromProto(*parsed, &converted); });
  std::printf(
      "%-10s %4zu B | ring %4.0f | send: read+measure %4.0f, encode into payload %4.0f "
      "(protobuf: ToProto+header %4.0f, ByteSize %4.0f, serialize %4.0f) | receive: "
      "deserialize %3.0f, decode+emit %4.0f (protobuf: parse %4.0f, FromProto %3.0f) | "
      "ns/sample\n",
      std::string(T::kTypeName).c_str(), taken.bytes.size(), emit_ns, read_encoding_ns - emit_ns,
      encode_ns, to_proto_ns - emit_ns, size_ns, proto_encode_ns, take_ns, decode_ns - emit_ns,
      parse_ns, from_proto_ns);
}

}  // namespace

void ProfileCodecs() {
  ProfileCodec<vtp::ContactSet>();
  ProfileCodec<vtp::Twist>();
}

}  // namespace dds_bench
