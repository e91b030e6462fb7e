// The hand-written encoders of ContactSet and Twist write exactly protobuf's bytes
// (ToProto + header + SerializeAsString) for pseudo-random payloads with edge values,
// and the registered wire types (codec) and a generic ProtoWireType (protobuf) of the
// same type give the same bytes off a port.

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "pipeline/clock.h"
#include "tests/wire/wire_codec_rig.h"
#include "wire/proto_wire_type.h"
#include "wire/wire_type.h"

namespace vtp::io::codec_test {
namespace {

template <class T>
void ExpectBytesAsProtobuf(std::uint64_t seed, int samples) {
  Rng rng(seed);
  for (int i = 0; i < samples; ++i) {
    const bool valid = i % 2 == 0;
    const Message<T> m = RandomMessage(rng, static_cast<const T*>(nullptr), valid);
    const std::string source = RandomAscii(rng, 40);
    const std::string frame_id = i % 5 == 0 ? std::string() : RandomAscii(rng, 200);
    const std::string expected = ProtoBytes(m, source, frame_id);
    ASSERT_EQ(CodecBytes(m, source, frame_id), expected) << T::kTypeName << " sample " << i;
  }
}

TEST(WireCodecEncode, ContactSetBytesAreProtobufs) { ExpectBytesAsProtobuf<ContactSet>(1, 20000); }

TEST(WireCodecEncode, TwistBytesAreProtobufs) { ExpectBytesAsProtobuf<Twist>(2, 20000); }

TEST(WireCodecEncode, EmptyAndFullContactListsAndAllZero) {
  Message<ContactSet> m;
  EXPECT_EQ(CodecBytes(m, "", ""), ProtoBytes(m, "", ""));
  EXPECT_EQ(CodecBytes(m, "", ""), std::string("\x0a\x00", 2));  // a present, empty header
  m.payload.count = ContactSet::kMaxContacts;                    // eight all-zero contacts
  EXPECT_EQ(CodecBytes(m, "", ""), ProtoBytes(m, "", ""));
  for (auto& c : m.payload.contacts) {
    c.id = -1;
    c.taxels = 1 << 30;
    c.x_m = c.y_m = c.force_n = c.orientation_rad = c.eccentricity = c.area_m2 = -0.0;
    c.peak_pressure_pa = c.phi_rad = c.shear_x_m = c.shear_y_m = 1e308;
    c.velocity_x_m_s = c.velocity_y_m_s = 5e-324;
  }
  m.seq = ~0ull;
  m.stamp_ns = -1;
  m.origin_ns = INT64_MIN;
  const std::string long_name(300, 'x');  // a 2-byte length
  EXPECT_EQ(CodecBytes(m, long_name, long_name), ProtoBytes(m, long_name, long_name));

  Message<Twist> t;
  EXPECT_EQ(CodecBytes(t, "", ""), ProtoBytes(t, "", ""));
  t.payload.body.assign(std::string(31, 'b'));
  t.payload.base.assign(std::string("a\0b", 3));
  t.payload.linear_m_s = {-0.0, 0.0, 1.0};
  EXPECT_EQ(CodecBytes(t, "s.out", "tool"), ProtoBytes(t, "s.out", "tool"));
}

struct Holder final : Stage {
  std::string_view kind() const override { return "Holder"; }
  void Process() override {}
};

// Off a port, the registered wire type (with its codec) and a generic ProtoWireType of
// the same type write the same bytes through ReadSerialized and ReadEncoding.
template <class T, class Proto>
void ExpectWireTypesAgree(std::uint64_t seed) {
  const WireType& fast = *FindWireType(T::kTypeName);
  const ProtoWireType<T, Proto> generic;
  SimulatedClock clock;
  Holder producer, reader;
  producer.set_clock(&clock);
  reader.set_clock(&clock);
  OutputPort<T> out{producer, "out"};
  auto fast_in = fast.MakeInput(reader, "fast");
  auto generic_in = generic.MakeInput(reader, "generic");
  std::vector<std::unique_ptr<EdgeBase>> edges;
  edges.push_back(ConnectPorts(out, *fast_in, 4, Overflow::kBlock));
  edges.push_back(ConnectPorts(out, *generic_in, 4, Overflow::kBlock));
  Rng rng(seed);
  for (int i = 0; i < 200; ++i) {
    clock.Set(static_cast<std::int64_t>(rng() >> 1));
    out.Emit(RandomMessage(rng, static_cast<const T*>(nullptr), true).payload,
             static_cast<std::int64_t>(rng()));
    std::string a, b;
    WireEnvelope ea, eb;
    if (i % 2 == 0) {
      ASSERT_TRUE(fast.ReadSerialized(*fast_in, "producer.out", "left", a, ea));
    } else {
      const WireEncoding* e = fast.ReadEncoding(*fast_in, "producer.out", "left", ea);
      ASSERT_NE(e, nullptr);
      a.assign(e->size(), '\0');
      e->EncodeTo(reinterpret_cast<std::uint8_t*>(a.data()));
    }
    ASSERT_TRUE(generic.ReadSerialized(*generic_in, "producer.out", "left", b, eb));
    ASSERT_EQ(a, b) << i;
    EXPECT_TRUE(SameEnvelope(ea, eb));
  }
  WireEnvelope e;
  EXPECT_EQ(fast.ReadEncoding(*fast_in, "producer.out", "left", e), nullptr);  // none waits
}

TEST(WireCodecEncode, RegisteredContactSetTypeWritesGenericBytes) {
  ExpectWireTypesAgree<ContactSet, v1::ContactSet>(3);
}

TEST(WireCodecEncode, RegisteredTwistTypeWritesGenericBytes) {
  ExpectWireTypesAgree<Twist, v1::Twist>(4);
}

TEST(WireCodecEncode, OtherTypesEncodeThroughProtobuf) {
  // A type without a codec: ReadEncoding gives protobuf's bytes of the message.
  const WireType& type = *FindWireType("TactileEvent");
  SimulatedClock clock;
  Holder producer, reader;
  producer.set_clock(&clock);
  reader.set_clock(&clock);
  OutputPort<TactileEvent> out{producer, "out"};
  auto in = type.MakeInput(reader, "in");
  const auto edge = ConnectPorts(out, *in, 4, Overflow::kBlock);
  TactileEvent event;
  event.force_n = 2.5;
  out.Emit(event, 7);
  WireEnvelope envelope;
  const WireEncoding* encoding = type.ReadEncoding(*in, "producer.out", "", envelope);
  ASSERT_NE(encoding, nullptr);
  std::string bytes(encoding->size(), '\0');
  encoding->EncodeTo(reinterpret_cast<std::uint8_t*>(bytes.data()));
  v1::TactileEvent proto;
  ASSERT_TRUE(proto.ParseFromString(bytes));
  EXPECT_EQ(proto.force_n(), 2.5);
  EXPECT_EQ(proto.header().origin_ns(), 7);
  EXPECT_EQ(proto.header().source(), "producer.out");
}

}  // namespace
}  // namespace vtp::io::codec_test
